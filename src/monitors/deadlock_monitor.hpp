// Deadlocks and stalls, observed from outside the protocol (DESIGN.md §4).
//  - The wait-for graph has an edge a -> b when vehicle a waits to enter a cell
//    that vehicle b physically holds (stands on, or moves to or from). A cycle that
//    lasts at least T_dl is a deadlock: counted once, with its duration, and "open"
//    if it still stands at the end.
//  - A vehicle with work left that has not started a move for `stall_s` (300 s,
//    SUMO's default teleport threshold) is stalled.
// What a vehicle waits for is told by the vehicle side (set_wanted); who holds a
// cell it follows from the world's events itself. The graph is judged once per
// instant, as it stands after everything that happened at that instant, so a want
// cleared and set again at one instant does not restart a cycle's clock.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <vector>

#include "core/event_queue.hpp"
#include "worlds/world.hpp"

namespace afada {

struct DeadlockParams {
  double min_duration_s = 10.0;  // T_dl: shorter cycles are waits that resolved
  double stall_s = 300.0;
};

struct DeadlockRecord {
  std::vector<VehicleId> vehicles;  // in id order
  double start_s = 0.0;
  std::optional<double> end_s;  // none while it stands
};

struct StallSummary {
  std::size_t vehicles = 0;  // distinct vehicles stalled at least once
  std::size_t episodes = 0;
  double longest_s = 0.0;
};

class DeadlockMonitor final : public WorldObserver {
 public:
  DeadlockMonitor(const EventQueue& clock, const DeadlockParams& params = {});

  // The cell `v` waits to enter, or none when it is not waiting. May be told before
  // the vehicle enters the world.
  void set_wanted(VehicleId v, std::optional<Position> cell);
  // Whether `v` still has destinations to visit (a vehicle without work cannot
  // stall); work that resumes starts a fresh idle clock.
  void set_work_left(VehicleId v, bool work_left);

  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

  // Cycles that lasted at least T_dl (one still standing counts once its age
  // reaches T_dl, as open).
  std::vector<DeadlockRecord> deadlocks() const;
  std::size_t open() const;
  double total_s() const;  // summed durations, open ones up to now
  StallSummary stalls() const;

 private:
  struct VehicleState {
    bool present = false;
    std::optional<Position> wanted;
    bool work_left = true;
    SimTime last_move{0};
    bool stalled_now = false;
  };
  using Cycles = std::set<std::vector<VehicleId>>;

  // Before a change at a later instant, judges the graph as the last instant left it.
  void settle_before_change();
  Cycles cycles() const;
  void judge(const Cycles& now_standing, SimTime at);
  void account_stalls();
  void hold(VehicleId v, Position p);
  void release(VehicleId v, Position p);
  // Every change of a wanted cell goes through here (it counts who wants what).
  void want(VehicleId v, std::optional<Position> cell);

  const EventQueue& clock_;
  DeadlockParams params_;
  std::map<VehicleId, VehicleState> vehicles_;
  std::map<Position, std::set<VehicleId>> holders_;
  std::optional<SimTime> unjudged_since_;  // an instant whose changes are not judged yet
  // Whether the wait-for graph changed since it was last judged: a cell changes
  // holders while someone wants it, or a vehicle's wish or presence changes. An
  // unchanged graph has the same cycles, and judging them again changes nothing.
  bool graph_changed_ = false;
  std::map<Position, std::size_t> wanted_by_;           // how many vehicles want each cell
  std::map<std::vector<VehicleId>, SimTime> standing_;  // cycles as last judged, and since when
  std::vector<DeadlockRecord> ended_;                   // cycles that lasted >= T_dl and ended
  std::map<VehicleId, std::size_t> stall_episodes_;
  double longest_stall_s_ = 0.0;
};

}  // namespace afada
