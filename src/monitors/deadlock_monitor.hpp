// Deadlocks and stalls, observed from outside the protocol (docs/architecture.md,
// "DeadlockMonitor").
//  - A waiting vehicle wants the cells it has asked for since it last moved: the
//    cells ahead of it that it was refused. Any one of them would do (an OR-wait: a
//    cell may send it on by another way after a refusal, a searcher tries several
//    bays). The wait-for graph has an edge a -> b when a wants a cell that vehicle b
//    physically holds (stands on, or moves to or from).
//  - A deadlock is a knot: a set of waiting vehicles in which every cell each one
//    wants is held by another vehicle of the set, every vehicle of which waits for
//    every other (a strongly connected set that no edge leaves). Vehicles queued
//    behind a knot are caught in it but not part of it. With one want per vehicle a
//    knot is a plain cycle, each vehicle waiting for the next. A knot that lasts at
//    least T_dl is counted once, with its duration, and "open" if it still stands at
//    the end.
//  - A vehicle with work left that has not started a move for `stall_s` (300 s,
//    SUMO's default teleport threshold) is stalled.
// What a vehicle waits for is told by the vehicle side (set_wanted); who holds a
// cell it follows from the world's events itself. The graph is judged once per
// instant, as it stands after everything that happened at that instant, so a want
// cleared and set again at one instant does not restart a knot's clock.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <unordered_map>
#include <vector>

#include "core/event_queue.hpp"
#include "worlds/world.hpp"

namespace afada {

struct DeadlockParams {
  double min_duration_s = 10.0;  // T_dl: shorter cycles are waits that resolved
  double stall_s = 300.0;
};

struct DeadlockRecord {
  std::vector<VehicleId> vehicles;  // the knot, in id order
  double start_s = 0.0;
  std::optional<double> end_s;  // none while it stands
  // Vehicles caught in it (it, and those that can only wait for it, directly or
  // not): when it was found, or at the end if it still stands then and more are.
  std::size_t caught = 0;
};

// The knots as of now, with what the reports say of them.
struct DeadlockSummary {
  std::vector<DeadlockRecord> knots;  // as deadlocks()
  std::size_t open = 0;
  double total_s = 0.0;  // summed durations, open ones up to now
};

struct StallSummary {
  std::size_t vehicles = 0;  // distinct vehicles stalled at least once
  std::size_t episodes = 0;
  double longest_s = 0.0;
};

class DeadlockMonitor final : public WorldObserver {
 public:
  DeadlockMonitor(const EventQueue& clock, const DeadlockParams& params = {});

  // A cell `v` was refused and waits to enter (added to those it wants since it
  // last moved), or none: it waits for no cell (and wants none). May be told before
  // the vehicle enters the world.
  void set_wanted(VehicleId v, std::optional<Position> cell);
  // Whether `v` still has destinations to visit (a vehicle without work cannot
  // stall); work that resumes starts a fresh idle clock.
  void set_work_left(VehicleId v, bool work_left);

  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

  // Knots that lasted at least T_dl (one still standing counts once its age
  // reaches T_dl, as open).
  std::vector<DeadlockRecord> deadlocks() const;
  DeadlockSummary summary() const;  // judges the graph once for all three
  std::size_t open() const { return summary().open; }
  double total_s() const { return summary().total_s; }
  StallSummary stalls() const;

 private:
  struct VehicleState {
    bool present = false;
    std::vector<Position> wants;  // since its last move, at most one per neighbour
    std::vector<Position> holds;  // the cell it stands on, or the two it moves between
    bool work_left = true;
    SimTime last_move{0};
    bool touched = false;  // its edges may have changed since the last judgment
  };
  struct Since {
    SimTime since;
    std::size_t caught = 0;  // vehicles caught in it when it was found
  };
  using Standing = std::map<std::vector<VehicleId>, Since>;  // knots standing, in id order
  struct PositionHash {
    std::size_t operator()(const Position& p) const noexcept {
      return std::hash<std::uint64_t>{}((static_cast<std::uint64_t>(static_cast<std::uint32_t>(p.x)) << 32U) |
                                        static_cast<std::uint32_t>(p.y));
    }
  };
  using ByCell = std::unordered_map<Position, std::vector<VehicleId>, PositionHash>;
  class Search;  // one judgment's view of the wait-for graph (deadlock_monitor.cpp)

  // Before a change at a later instant, judges the graph as the last instant left it.
  void settle_before_change();
  // The knots standing after the changes to the touched vehicles, judged at `at`:
  // knots that no longer stand end (recorded if they lasted T_dl), new ones start.
  void judge(const std::vector<VehicleId>& touched, SimTime at, Standing& standing,
             std::vector<DeadlockRecord>& ended) const;
  // v's idle time ends now (it moves, has no work left, or leaves): a stall episode
  // if it lasted stall_s.
  void end_idle(VehicleId v, const VehicleState& s);
  // Every change to the graph goes through these: they keep who holds and who wants
  // each cell, and mark the vehicles whose edges may have changed.
  VehicleState& state(VehicleId v);
  void touch(VehicleId v);
  void hold(VehicleId v, Position p);
  void release(VehicleId v, Position p);
  void want(VehicleId v, Position cell);
  void want_nothing(VehicleId v);

  const EventQueue& clock_;
  DeadlockParams params_;
  std::vector<VehicleState> vehicles_;  // by id (vehicle ids are small and dense)
  ByCell holders_;
  ByCell wanters_;
  std::optional<SimTime> unjudged_since_;  // an instant whose changes are not judged yet
  // The vehicles whose edges may have changed since the graph was last judged: a
  // new knot contains one of them, and a standing knot ends only if one of its own
  // vehicles is among them (no edge leaves a knot, so nothing outside can undo it).
  std::vector<VehicleId> touched_;
  Standing standing_;                  // knots as last judged, and since when
  std::vector<DeadlockRecord> ended_;  // knots that lasted >= T_dl and ended
  std::map<VehicleId, std::size_t> stall_episodes_;
  double longest_stall_s_ = 0.0;
};

}  // namespace afada
