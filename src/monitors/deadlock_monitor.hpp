// Deadlocks and stalls, observed from outside the protocol (DESIGN.md §4).
//  - The wait-for graph has an edge a -> b when vehicle a waits to enter a cell
//    that vehicle b physically holds. A cycle that lasts at least T_dl is a deadlock:
//    counted once, with its duration, and "open" if it still stands at the end.
//  - A vehicle with work left that has not started a move for `stall_s` (300 s,
//    SUMO's default teleport threshold) is stalled.
// What a vehicle waits for is told by the vehicle side (set_wanted); who holds a
// cell comes from the safety monitor's occupancy, which follows the world alone.
// The graph is re-examined at every change, so times are exact.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "core/event_queue.hpp"
#include "monitors/safety_monitor.hpp"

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
  DeadlockMonitor(const EventQueue& clock, const SafetyMonitor& occupancy, const DeadlockParams& params = {});

  // The cell `v` waits to enter, or none when it is not waiting.
  void set_wanted(VehicleId v, std::optional<Position> cell);
  // Whether `v` still has destinations to visit (a done vehicle cannot stall).
  void set_work_left(VehicleId v, bool work_left);

  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

  // Cycles that lasted at least T_dl (those still standing are counted once their
  // age reaches T_dl, and as open).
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
  void update();
  void account_stalls();

  const EventQueue& clock_;
  const SafetyMonitor& occupancy_;
  DeadlockParams params_;
  std::map<VehicleId, VehicleState> vehicles_;
  std::map<std::vector<VehicleId>, SimTime> standing_;  // cycles now, and since when
  std::vector<DeadlockRecord> ended_;                   // cycles that lasted >= T_dl and ended
  std::map<VehicleId, std::size_t> stall_episodes_;
  double longest_stall_s_ = 0.0;
};

}  // namespace afada
