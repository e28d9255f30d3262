// The SUMO world backend: the World interface carried out by SUMO
// vehicles through libsumo, in process. A vehicle at rest on a cell is held by a
// stop at the end of an edge into that cell's junction; a move to a neighbour
// extends its route by that edge (a drive through several cells, by all of their
// edges), sets a stop at the end and resumes; it has arrived when SUMO says it
// stopped there, and passed a cell of a drive when SUMO has it off the edge into
// that cell (docs/sumo-backend.md). Teleporting is off.
//
// The world owns its parts, one job each: our footprint oracle, which watches
// SUMO's own state for safety apart from the world's events (footprint_oracle.hpp);
// what sumo-gui shows (sumo_gui_view.hpp); the replay recorder (replay_recorder.hpp);
// and the wall-clock profiler (step_profiler.hpp). Anything SUMO throws, and any
// vehicle that vanishes, is counted, never ignored.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/grid_map.hpp"
#include "core/side_thread.hpp"
#include "sumo/footprint_oracle.hpp"
#include "sumo/replay_recorder.hpp"
#include "sumo/step_profiler.hpp"
#include "sumo/sumo_api.hpp"
#include "sumo/sumo_gui_view.hpp"
#include "sumo/sumo_session.hpp"
#include "sumo/sumo_world_params.hpp"
#include "sumo_files/sumo_network.hpp"
#include "worlds/world.hpp"

namespace afada::sumo {

class SumoWorld final : public World {
 public:
  SumoWorld(const GridMap& map, const SumoWorldParams& params);
  ~SumoWorld() override;

  void enter(VehicleId v, Position at) override;
  void start_move(VehicleId v, Direction d) override;
  // SUMO is given the whole drive at once: a route through every cell and one stop,
  // at the end of the last edge. Each cell passed (the vehicle leaves the edge into
  // it) is an arrival, and the vehicle's next start_move carries on along it.
  void start_move_through(VehicleId v, Direction d, const std::vector<Direction>& then) override;
  void leave(VehicleId v) override;
  std::optional<VehiclePose> pose(VehicleId v) const override;
  void run_until(EventQueue& queue, SimTime until) override;
  void begin_scenario() override;

  const SumoWorldParams& params() const { return params_; }
  // The longest move the protocol timing must assume (sumo_world_params.hpp).
  double move_time_bound_s() const { return sumo::move_time_bound_s(params_); }

  // The parts. The replay can be written until the world closes (it names SUMO's
  // time then as its end).
  const FootprintOracle& oracle() const { return oracle_; }
  SumoGuiView& view() { return view_; }
  const SumoGuiView& view() const { return view_; }
  const ReplayRecorder& replay() const { return replay_; }
  const StepProfiler& profiler() const { return profiler_; }

  // Commands SUMO refused, and vehicles that vanished from SUMO without leaving.
  std::size_t sumo_errors() const { return errors_.size(); }
  const std::vector<std::string>& error_messages() const { return errors_; }
  std::size_t vanished() const { return vanished_; }
  double sumo_time_s() const;
  std::uint64_t steps() const { return steps_; }
  // Moves for which SUMO was given a new route: the others went straight on along
  // the one they had (MoveRoute).
  std::uint64_t routes_set() const { return routes_set_; }
  // Vehicles in SUMO summed over steps.
  std::uint64_t vehicle_steps() const { return vehicle_steps_; }
  // The profiler's table (step_profiler.hpp) with this run's figures.
  nlohmann::ordered_json wall_table(double wall_s) const;

 private:
  // A move's route in SUMO: the edge the vehicle stands on, the granted one, and up
  // to kStraightOn edges straight on beyond it (a later move that goes straight on
  // needs no new route). Keyed by the edge it stands on and the edges of the drive,
  // joined by '>'.
  static constexpr std::size_t kStraightOn = 3;
  struct MoveRoute {
    std::string id;
    std::vector<std::string> edges;
  };
  struct Car {
    bool present = false;
    Position at;
    std::optional<Position> to;
    std::string edge;              // the edge it stands at the end of, or drives on
    bool command_pending = false;  // the move is not in SUMO yet: the call waits, or SUMO has it not stopped yet
    // The SUMO time it was first seen stopped at its cell. A stop lasts at least one
    // step (as it does in a route file, so the replay is exact).
    std::optional<double> stopped_since;
    bool stop_reported = false;        // SUMO listed its stop at `edge` as begun: no need to ask whether it stands
    const MoveRoute* route = nullptr;  // its route in SUMO since its last new one, with `edge` at edges[on]
    std::size_t on = 0;
    // Driving through: the cells after `to` it drives on into without stopping (its
    // SUMO stop is at the end of the edge into the last), and whether it has just
    // passed `at` at speed, so that its next start_move only follows SUMO.
    std::vector<Position> through;
    bool rolling = false;
  };
  Car& car(VehicleId v, const char* what);
  void insert(VehicleId v, Position at, const std::string& edge);
  void begin_move(VehicleId v, Car& c, Direction d, std::vector<Position> through);
  bool try_command(VehicleId v, Car& c);
  void send_move(VehicleId v, Car& c, const std::vector<std::string>& drive, bool bay, double now);
  const MoveRoute& move_route(const Car& c, const std::vector<std::string>& drive, bool bay);
  static std::vector<Position> drive_cells(const Car& c);
  bool follows_route(const Car& c, const std::vector<std::string>& drive) const;
  void note_passes();
  bool passed(const std::string& id, const Car& c);
  void remove(VehicleId v);
  StepNews step_beside(EventQueue& queue, SimTime next);
  StepNews step_alone(EventQueue& queue, SimTime next);
  StepNews read_step(SimTime next);
  void note_arrivals(double t_s, const StepNews& news);
  std::vector<std::uint32_t> arrived_now(double t_s, const StepNews& news);
  void note_error(const std::string& what);
  void after_step(double t_s);
  void send_pending();
  void send_deferred();
  void timed_step();
  void to_sumo(std::function<void()> call);
  void beside_step_check(const char* what) const;

  SumoWorldParams params_;
  NetworkCells cells_;
  std::unique_ptr<SumoSession> session_;
  SumoApi& api_;  // the session's
  FootprintOracle oracle_;
  SumoGuiView view_;
  ReplayRecorder replay_;
  StepProfiler profiler_;
  std::deque<Car> cars_;  // a car stays in place as others are added (the commands for it point to it)
  std::uint64_t routes_ = 0;
  std::unordered_map<std::string, MoveRoute> move_routes_;  // nodes stay put: cars point at them
  std::uint64_t steps_ = 0;
  std::uint64_t routes_set_ = 0;
  std::uint64_t vehicle_steps_ = 0;
  std::vector<std::pair<std::uint32_t, Car*>> pending_;  // cars whose move waits for SUMO to hold them (unordered)
  std::vector<std::uint32_t> driving_through_;           // cars with cells still to pass at speed
  // Moves SUMO refused, with SUMO's time then: reported as arrived after the next step.
  std::vector<std::pair<std::uint32_t, double>> given_up_;
  // Two threads: while the side thread runs the events beside SUMO's step, what
  // they ask of SUMO waits here (deferring_), to be sent in order before the next
  // step, beside the next step's events.
  std::unique_ptr<SideThread> side_;
  bool deferring_ = false;
  std::thread::id sumo_thread_;  // the one that runs run_until: steps SUMO, reads it, sends it the queued calls
  std::vector<std::function<void()>> deferred_;
  std::size_t vanished_ = 0;
  std::set<std::string> removed_;  // left the system; SUMO reports them on the next step
  std::vector<std::string> errors_;
};

}  // namespace afada::sumo
