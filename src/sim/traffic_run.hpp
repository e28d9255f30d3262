// One traffic run of a scenario: the cells boot and their routing warms up, then
// vehicles enter, follow their cells (or, for the baseline, their own map), the
// dynamic environment and scripted changes happen, and the monitors watch. Times
// reported are scenario times: 0 is the end of the warm-up.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cells/cell_network.hpp"
#include "core/event_queue.hpp"
#include "monitors/deadlock_monitor.hpp"
#include "monitors/safety_monitor.hpp"
#include "sim/scenario.hpp"
#include "vehicles/guided_vehicle.hpp"
#include "vehicles/self_nav_vehicle.hpp"
#include "worlds/failure_process.hpp"
#include "worlds/grid_world.hpp"

namespace afada {

// One line of moves.csv: a move, or an entry (no `from`) or a leave (no `to`).
struct MoveRecord {
  VehicleId vehicle;
  double t_depart_s = 0.0;
  double t_arrive_s = 0.0;  // meaningless for a move still under way (below)
  std::optional<Position> from;
  std::optional<Position> to;
  bool under_way = false;  // a move not finished when the run stopped
};

struct VehicleOutcome {
  std::string name;
  std::uint64_t steps = 0;
  bool done = false;
  std::optional<double> entered_s;
  std::optional<double> done_s;  // when its last destination was reached
  std::size_t destinations_left = 0;
  std::optional<GuidedVehicleStats> protocol;  // AFADA vehicles only
  std::uint64_t goals = 0;                     // destinations reached (AFADA vehicles)
  // Parking (VehicleSpec::park): the bay it found, when it parked and set off again.
  std::optional<Position> bay;
  std::optional<double> parked_s;
  std::optional<double> unparked_s;
  // Work left at the end and no destination reached (nor entry) for the last
  // stall_s: stuck, whether standing (a stall) or going round in circles, which
  // neither a wait-for cycle nor a stall shows.
  bool no_progress = false;
};

class TrafficRun final : private WorldObserver {
 public:
  // The world is the scenario's backend: the built-in grid when `world` is null, or
  // one the caller made (the SUMO backend, see sumo/sumo_world.hpp) on `queue()`.
  using WorldFactory = std::function<std::unique_ptr<World>(EventQueue&, const Scenario&)>;
  explicit TrafficRun(Scenario scenario, const WorldFactory& make_world = {});
  TrafficRun(const TrafficRun&) = delete;
  TrafficRun& operator=(const TrafficRun&) = delete;
  ~TrafficRun();

  // `progress(now_s, limit_s)` about every simulated 10 s, scenario time.
  void run(const std::function<void(double, double)>& progress = {});

  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return *world_; }
  const CellNetwork& network() const { return network_; }
  const SafetyMonitor& safety() const { return safety_; }
  const DeadlockMonitor& deadlocks() const { return deadlock_; }
  // Moves, entries and leaves that ended, in the order they ended.
  const std::vector<MoveRecord>& moves() const { return moves_; }
  // Moves still under way when the run stopped (under_way set), by departure time
  // and vehicle: each holds both of its cells to the end.
  std::vector<MoveRecord> unfinished_moves() const;
  const FailureProcess* failures() const { return failures_.get(); }
  // The AFADA vehicle of index `i` once started (else null).
  const GuidedVehicle* guided(std::size_t i) const { return i < guided_.size() ? guided_[i].get() : nullptr; }
  std::vector<VehicleOutcome> outcomes() const;
  bool all_done() const;
  double warmup_s() const { return warmup_s_; }
  bool warmup_converged() const { return warmup_converged_; }
  double end_s() const;  // scenario time when the run stopped
  std::uint64_t events_executed() const { return queue_.executed(); }

 private:
  void warm_up();
  void start_vehicles();
  void apply(const ScriptedEvent& e);
  void note_finished();
  void started(std::uint32_t k);
  // Lifelong vehicles: a new destination for the one that reached `reached`.
  GuidedVehicle::NextGoal next_goal_for(std::size_t vehicle);
  double scenario_time() const { return to_seconds(queue_.now()) - warmup_s_; }

  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

  Scenario scenario_;
  EventQueue queue_;
  CellNetwork network_;
  std::unique_ptr<World> world_;
  SafetyMonitor safety_;
  DeadlockMonitor deadlock_;
  std::unique_ptr<FailureProcess> failures_;
  std::vector<std::unique_ptr<GuidedVehicle>> guided_;
  // Indices into guided_ of those that have started and not left the system, in
  // order; and how many have not started yet.
  std::vector<std::uint32_t> unfinished_;
  std::size_t not_started_ = 0;
  std::vector<std::unique_ptr<SelfNavVehicle>> self_nav_;
  std::vector<double> departed_at_;  // per vehicle, the start of its current move
  // Per vehicle, the cells of its move under way, if any.
  std::vector<std::optional<std::pair<Position, Position>>> moving_;
  std::vector<bool> finished_noted_;
  std::vector<MoveRecord> moves_;
  // Lifelong goals: the cells mutually reachable with a vehicle's start, one list
  // per such component of the map (shared by the vehicles in it), by cell.
  std::vector<std::shared_ptr<const std::vector<CellId>>> goal_pool_of_;
  double warmup_s_ = 0.0;
  bool warmup_converged_ = false;
};

}  // namespace afada
