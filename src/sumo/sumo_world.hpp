// The SUMO world backend: the World interface carried out by SUMO
// vehicles through libsumo, in process. A vehicle at rest on a cell is held by a
// stop at the end of an edge into that cell's junction; a move to a neighbour
// extends its route by exactly that edge, sets a stop at its end and resumes; it
// has arrived when SUMO says it stopped there (docs/sumo-backend.md). Teleporting is off.
//
// It also watches SUMO's own state for safety, apart from the world's events:
// after every step, each vehicle's body (edge, lane position, length) gives the
// cells it covers, and two vehicles covering one cell are a collision (our oracle),
// next to SUMO's own collision detection (--collision.action warn). Anything SUMO
// throws, and any vehicle that vanishes, is counted, never ignored.
#pragma once

#include <array>
#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "core/grid_map.hpp"
#include "core/side_thread.hpp"
#include "sumo/sumo_api.hpp"
#include "sumo/sumo_session.hpp"
#include "sumo_files/sumo_network.hpp"
#include "worlds/world.hpp"

namespace afada::sumo {

struct SumoWorldParams {
  std::filesystem::path net_file;  // built by write_network for the same cells and cell size
  std::set<Position> added_cells;  // cells scripted events add (in the network from the start)
  double cell_size_m = 8.0;
  double step_s = 0.1;
  // The vehicle type, "afada": shorter than half a cell, so that at rest (front at
  // the junction) its body lies wholly in that cell; no speed deviation.
  double length_m = 3.2;
  double max_speed_mps = 8.0;
  double accel = 2.6;  // SUMO's defaults for a passenger car
  double decel = 4.5;
  // Where SUMO writes fcd, tripinfo, summary, statistics and collisions; none: no files.
  std::optional<std::filesystem::path> output_dir;
  double fcd_period_s = 0.0;  // > 0: fcd.xml and summary.xml every so many seconds, not every step (big runs)
  // libsumo in process by default; libtraci with `sumo` or `sumo-gui` (pictures).
  SessionOptions session;
  // > 0: from the scenario's start, SUMO's time runs at most this many times as
  // fast as the wall clock (1: real time, to watch in sumo-gui); 0: flat out.
  double realtime = 0.0;
  // The cells' events of each step run on a second thread while SUMO steps (the
  // results are the same either way; docs/sumo-backend.md, "Two cores").
  bool two_threads = true;
};

// Screenshots of sumo-gui's view (libtraci with sumo-gui only): frame_00000.png,
// frame_00001.png, ... into `dir`, one every `every_s` from the scenario's start.
struct FrameOptions {
  double every_s = 0.0;
  std::filesystem::path dir;
  int width = 800;
  int height = 800;
};

// The longest a move from one cell centre to the next can take with these
// parameters: the rest-to-rest profile, plus a quarter and two steps for SUMO's
// discrete stopping (what the reservation timing must assume).
double move_time_bound_s(const SumoWorldParams& p);

// Whether our oracle's reads of a moving vehicle come less than an edge's length
// (one cell) of driving apart. It reads the vehicle again at the first step at
// which it could have reached the next place where its cover changes, at most a
// cell less its length ahead; so between reads it drives less than that plus one
// step at top speed. If a step at top speed is shorter than the vehicle, that is
// less than an edge: a vehicle found no further back on its lane than at its last
// read is still on the same edge (on the next one it would be further back), and
// SUMO need not be asked which edge that is.
bool reads_less_than_an_edge_apart(const SumoWorldParams& p);

struct SumoSafetyEvent {
  double t_s;
  Position cell;
  std::string first, second;  // SUMO vehicle ids
};

class SumoWorld final : public World {
 public:
  SumoWorld(const GridMap& map, const SumoWorldParams& params);
  ~SumoWorld() override;

  void enter(VehicleId v, Position at) override;
  void start_move(VehicleId v, Direction d) override;
  void leave(VehicleId v) override;
  std::optional<VehiclePose> pose(VehicleId v) const override;
  void run_until(EventQueue& queue, SimTime until) override;
  void begin_scenario() override;

  // Draws every cell as a filled square under the roads, coloured by `colour_of`
  // (asked again after every step; only changes are sent to SUMO). For sumo-gui.
  void paint_cells(std::function<Rgba(Position)> colour_of);
  // Takes frames from the scenario's start on (begin_scenario), or from now if it
  // has begun.
  void take_frames(const FrameOptions& frames);
  std::size_t frames_taken() const { return frames_taken_; }

  static std::string sumo_id(VehicleId v);                                 // "v3"
  static std::optional<VehicleId> vehicle_of(const std::string& sumo_id);  // "v3" -> 3; none for others

  // Writes DIR/replay.sumocfg, replay.rou.xml and replay.gui.xml, next to the
  // network (DIR/network.net.xml): each vehicle's route with a stop at every cell
  // it rested on, released at the times this run released it, so that stock
  // `sumo-gui -c DIR/replay.sumocfg` replays the run vehicle for vehicle without
  // afada. Call after the run, before the world closes.
  void write_replay(const std::filesystem::path& dir, const std::string& net_file_name) const;

  // Our oracle: cell overlaps seen in SUMO's state (each pair and cell counted once
  // per episode), and SUMO's own collision count.
  const std::vector<SumoSafetyEvent>& overlaps() const { return overlaps_; }
  std::size_t sumo_collisions() const { return sumo_collisions_; }
  // Commands SUMO refused, and vehicles that vanished from SUMO without leaving.
  std::size_t sumo_errors() const { return errors_.size(); }
  const std::vector<std::string>& error_messages() const { return errors_; }
  std::size_t vanished() const { return vanished_; }
  double sumo_time_s() const;
  std::uint64_t steps() const { return steps_; }
  // Moves for which SUMO was given a new route: the others went straight on along
  // the one they had (MoveRoute).
  std::uint64_t routes_set() const { return routes_set_; }
  // Vehicles in SUMO summed over steps, and the wall time spent inside
  // Simulation::step() (wall clock: not deterministic, reported apart).
  std::uint64_t vehicle_steps() const { return vehicle_steps_; }
  double wall_in_step_s() const { return wall_in_step_s_; }
  // Wall time of the events the side thread ran beside SUMO's steps (two threads).
  double wall_beside_step_s() const { return side_ ? side_->busy_s() : 0.0; }
  // The same since the scenario began (after the routing warm-up), up to now.
  double wall_since_scenario_s() const {
    return scenario_begun_ ? std::chrono::duration<double>(std::chrono::steady_clock::now() - begun_wall_).count()
                           : 0.0;
  }
  double wall_in_step_since_scenario_s() const { return wall_in_step_s_ - in_step_at_begin_s_; }
  // Where the wall time outside Simulation::step() went, in seconds (wall clock).
  struct OutsideStep {
    double events_s = 0.0;         // events this thread ran itself (not beside a step)
    double waiting_s = 0.0;        // for the side thread's events, after SUMO's step was done
    double sumo_commands_s = 0.0;  // moves, inserts and removals sent to SUMO (libsumo's own work included)
    double oracle_s = 0.0;         // reading SUMO after the step: news, footprints, SUMO's collisions
    double arrivals_s = 0.0;       // arrivals reported, cells painted, frames, real-time pacing
  };
  const OutsideStep& outside_step() const { return outside_; }

 private:
  // What a replay needs of one vehicle: when SUMO got it, where, and when each
  // stop was released (the SUMO time at which the resume was sent).
  struct Trace {
    double depart_s = 0.0;
    std::vector<std::string> edges;
    std::vector<double> released_s;  // one per stop but the last
    std::optional<double> left_s;
    std::vector<bool> parking;  // one per stop: a parking stop (in a bay)
  };
  // A move's route in SUMO: the edge the vehicle stands on, the granted one, and up
  // to kStraightOn edges straight on beyond it (a later move that goes straight on
  // needs no new route). Keyed "FROM>TO" by the first two.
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
  };
  Car& car(VehicleId v, const char* what);
  std::optional<std::string> edge_into(Position cell) const;
  bool has_edge(Position from, Position to) const;
  bool try_command(VehicleId v, Car& c);
  const MoveRoute& move_route(const Car& c, const std::string& next, bool bay);
  // What SUMO said changed in the last step.
  struct StepNews {
    std::vector<std::string> departed, stops_started, stops_ended, arrived;
  };
  StepNews read_step(SimTime next);
  // Our oracle, after each step: the cells every body covers, from SUMO's state.
  void check_footprints(double t_s, const StepNews& news);
  void note_arrivals(double t_s, const StepNews& news);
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
  SumoApi* api_ = nullptr;  // the session's
  struct PaintedCell {
    Position cell;
    std::string polygon;
    Rgba colour;
  };
  std::function<Rgba(Position)> colour_of_;
  std::vector<PaintedCell> painted_;
  FrameOptions frames_;
  std::optional<double> next_frame_s_;
  std::size_t frames_taken_ = 0;
  bool scenario_begun_ = false;
  double begun_sumo_s_ = 0.0;
  double in_step_at_begin_s_ = 0.0;
  std::chrono::steady_clock::time_point begun_wall_;
  std::deque<Car> cars_;  // a car stays in place as others are added (the commands for it point to it)
  std::vector<Trace> traces_;
  std::uint64_t routes_ = 0;
  std::unordered_map<std::string, MoveRoute> move_routes_;  // nodes stay put: cars point at them
  std::uint64_t steps_ = 0;
  std::uint64_t routes_set_ = 0;
  std::uint64_t vehicle_steps_ = 0;
  double wall_in_step_s_ = 0.0;
  OutsideStep outside_;
  std::vector<SumoSafetyEvent> overlaps_;
  // Every vehicle in SUMO, in a slot of its own (slot_of), with the cells its body
  // covers (cell index y * width + x, -1 for none) as last read; the vehicles
  // covering each cell; the cells covered by more than one; and the vehicles that
  // move, with when to read each again.
  struct Body {
    std::string id;  // SUMO's
    std::array<int, 2> cells{-1, -1};
    bool in_sumo = false;  // read since SUMO inserted it, and not gone since
    bool moving = false;   // to be read again from read_at_s on
    bool listed = false;   // in moving_
    double read_at_s = 0.0;
    // SUMO's time when it was last known at rest (speed 0), if it is: from then on
    // its speed grows by at most its type's acceleration a step.
    std::optional<double> rest_s;
    // The edge it was on when last read on its lane, and its front's place there
    // (none once read parked off the lane, or gone from SUMO; only for ours).
    std::optional<std::pair<Position, Position>> edge;
    double front_m = 0.0;
  };
  static constexpr std::uint32_t kForeignSlot = 1u << 31;  // from here on: ids that are not ours
  std::uint32_t slot_of(const std::string& id);
  Body& body(std::uint32_t slot);
  void read_again(std::uint32_t slot, std::optional<double> rest_s);  // from the next check on
  double next_read_s(double t_s, std::optional<double> rest_s, double gap_m) const;
  void cover(std::uint32_t slot, std::array<int, 2> cells);
  void forget_body(const std::string& id);
  std::vector<std::pair<std::uint32_t, Car*>> pending_;  // cars whose move waits for SUMO to hold them (unordered)
  // Moves SUMO refused, with SUMO's time then: reported as arrived after the next step.
  std::vector<std::pair<std::uint32_t, double>> given_up_;
  std::vector<Body> bodies_;  // ours, by vehicle number
  std::vector<Body> foreign_bodies_;
  std::unordered_map<std::string, std::uint32_t> foreign_slots_;
  std::size_t bodies_in_sumo_ = 0;
  std::vector<std::vector<std::uint32_t>> covered_by_;  // by cell index
  std::set<int> crowded_;
  std::vector<std::uint32_t> moving_;  // slots, each once; those no longer moving leave at the next check
  // Two threads: while the side thread runs the events beside SUMO's step, what
  // they ask of SUMO waits here (deferring_), to be sent in order before the next
  // step, beside the next step's events.
  std::unique_ptr<SideThread> side_;
  bool deferring_ = false;
  std::thread::id sumo_thread_;  // the one that runs run_until: steps SUMO, reads it, sends it the queued calls
  std::vector<std::function<void()>> deferred_;
  std::set<std::pair<std::pair<std::string, std::string>, Position>> overlapping_;  // standing episodes
  std::size_t sumo_collisions_ = 0;
  std::size_t vanished_ = 0;
  std::set<std::string> removed_;  // left the system; SUMO reports them on the next step
  std::vector<std::string> errors_;
};

}  // namespace afada::sumo
