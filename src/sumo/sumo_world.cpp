#include "sumo/sumo_world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <utility>

namespace afada::sumo {

namespace {
// SUMO, started for `p` once the vehicle is known to fit its cell at rest.
std::unique_ptr<SumoSession> start_sumo(const SumoWorldParams& p) {
  if (!(p.length_m > 0.0 && p.length_m < p.cell_size_m / 2)) {  // at rest within its cell
    throw std::invalid_argument(
        fmt::format("SumoWorld: a vehicle of {} m does not fit half a {} m cell", p.length_m, p.cell_size_m));
  }
  return std::make_unique<SumoSession>(sumo_options(p), p.session);
}
}  // namespace

SumoWorld::SumoWorld(const GridMap& map, const SumoWorldParams& params)
    : params_(params),
      cells_(map, params.added_cells),
      session_(start_sumo(params)),
      api_(session_->api()),
      oracle_(cells_, params_, api_),
      view_(cells_, params_.cell_size_m, api_, [this](const std::string& what) { note_error(what); }),
      replay_(params_),
      profiler_(params_.realtime) {
  if (params.two_threads) side_ = std::make_unique<SideThread>();
  // No dawdling (sigma 0): a car the cells release drives off as fast as it can,
  // as SUMO native's cars in `afada parking native` do.
  api_.add_type({kVehicleType, params.length_m, 0.0, params.max_speed_mps, params.accel, params.decel, 0.0, 0.0});
}

SumoWorld::~SumoWorld() = default;

double SumoWorld::sumo_time_s() const {
  beside_step_check("sumo_time_s");
  return session_->time_s();
}

nlohmann::ordered_json SumoWorld::wall_table(double wall_s) const {
  return profiler_.table({params_.two_threads ? 2 : 1, side_ ? side_->busy_s() : 0.0, vehicle_steps_, wall_s});
}

// The events beside SUMO's step may ask SUMO nothing (they queue their calls with
// to_sumo): the thread that steps SUMO and reads it after is the only one to talk to it.
void SumoWorld::beside_step_check(const char* what) const {
  if (deferring_ && std::this_thread::get_id() != sumo_thread_) {
    throw std::logic_error(fmt::format("SumoWorld::{} asked SUMO beside its step", what));
  }
}

SumoWorld::Car& SumoWorld::car(VehicleId v, const char* what) {
  if (v.value >= cars_.size() || !cars_[v.value].present) {
    throw std::logic_error(fmt::format("SumoWorld::{}: {} is not in the world", what, to_string(v)));
  }
  return cars_[v.value];
}

void SumoWorld::note_error(const std::string& what) {
  errors_.push_back(fmt::format("t={:.1f} s: {}", sumo_time_s(), what));
}

void SumoWorld::enter(VehicleId v, Position at) {
  if (v.value < cars_.size() && cars_[v.value].present) {
    throw std::logic_error(fmt::format("SumoWorld::enter: {} is already in the world", to_string(v)));
  }
  while (cars_.size() <= v.value) cars_.emplace_back();  // a deque: the cars in it stay where they are
  const auto edge = cells_.edge_into(at);
  if (!edge) throw std::logic_error(fmt::format("SumoWorld::enter: no edge leads into {}", to_string(at)));
  Car& c = cars_[v.value] = Car{};
  c.present = true;
  c.at = at;
  c.edge = *edge;
  to_sumo([this, v, at, edge = *edge] { insert(v, at, edge); });
  notify_enter(v, at);
}

// The vehicle, into SUMO at rest at the end of `edge`, held there by a stop.
void SumoWorld::insert(VehicleId v, Position at, const std::string& edge) {
  const bool in_bay = cells_.map().at(at).kind == CellKind::Bay;  // placed in a bay: parked off the lane
  replay_.entered(v, session_->time_s(), edge, in_bay);
  oracle_.add_ours(v);
  const std::string id = sumo_id(v);
  const std::string route = fmt::format("r{}", routes_++);
  try {
    api_.add_route(route, {edge});
    api_.add_vehicle(id, route, kVehicleType, params_.cell_size_m);
    api_.set_stop(id, edge, params_.cell_size_m, in_bay);
  } catch (const std::exception& e) {
    note_error(fmt::format("{} cannot enter at {}: {}", id, to_string(at), e.what()));
  }
}

// Sends the move to SUMO once the vehicle is stopped (send_move); false while it
// is not, or stopped this very step (it is held one step).
bool SumoWorld::try_command(VehicleId v, Car& c) {
  beside_step_check("try_command");
  const std::string id = sumo_id(v);
  const std::string next = edge_id(c.at, *c.to);
  try {
    if (!c.stop_reported && (api_.stop_state(id) & 1) == 0) return false;  // not stopped yet (just inserted)
    const double now = session_->time_s();
    if (!c.stopped_since) c.stopped_since = now;
    if (now <= *c.stopped_since + 1e-9) return false;  // stopped this very step: held one step
    // Parked off the aisle's lanes in a bay (a move off the floor, which SUMO
    // refuses below, has no cell to look at).
    const std::vector<Position> cells = drive_cells(c);
    const bool bay = cells_.map().has_cell(cells.back()) && cells_.map().at(cells.back()).kind == CellKind::Bay;
    std::vector<std::string> drive;
    for (std::size_t k = 1; k < cells.size(); ++k) drive.push_back(edge_id(cells[k - 1], cells[k]));
    send_move(v, c, drive, bay, now);
  } catch (const std::exception& e) {
    note_error(fmt::format("{} cannot move {} -> {}: {}", id, to_string(c.at), to_string(*c.to), e.what()));
    // Given up: SUMO will not report a stop for this move, so the world reports its
    // arrival after the next step all the same, and the monitors judge it. Whatever
    // route SUMO has now, the next move sets a new one.
    given_up_.push_back({v.value, session_->time_s()});
    c.route = nullptr;
    c.stop_reported = false;
    c.through.clear();  // no drive in SUMO: the vehicle's next moves are moves of their own
    return true;
  }
  c.edge = next;
  c.stopped_since.reset();
  c.stop_reported = false;
  return true;
}

// A stop at the end of the last edge of `drive` (the granted edge, and with a
// drive-through the edges of the cells after it), and the stop it stands at
// resumed at `now`. Its route goes on along `drive`, the one it had if that did (a
// move straight on), else a new one. Beyond its stop a route changes nothing SUMO
// does (the replay, whose routes are whole, reproduces the run), and it saves a
// command on most moves.
void SumoWorld::send_move(VehicleId v, Car& c, const std::vector<std::string>& drive, bool bay, double now) {
  const std::string id = sumo_id(v);
  if (follows_route(c, drive)) {
    ++c.on;  // its route goes on there already
  } else {
    c.route = &move_route(c, drive, bay);
    c.on = 1;
    api_.set_route_id(id, c.route->id);
    ++routes_set_;
  }
  api_.set_stop(id, drive.back(), params_.cell_size_m, bay);
  api_.resume(id);
  // Read from the next step on (SUMO does not list a resumed stop as ended); it
  // was stopped, so at rest now.
  oracle_.moving_from(id, now);
  replay_.released(v, session_->time_s(), drive, bay);
  if (drive.size() > 1) driving_through_.push_back(v.value);
}

// The cells of the move `c` is about to start: where it stands, the cell it moves
// to, and those it drives through after it.
std::vector<Position> SumoWorld::drive_cells(const Car& c) {
  std::vector<Position> cells{c.at, *c.to};
  cells.insert(cells.end(), c.through.begin(), c.through.end());
  return cells;
}

// Whether the route `c` has goes on along `drive` from where it stands.
bool SumoWorld::follows_route(const Car& c, const std::vector<std::string>& drive) const {
  if (!c.route || c.on + drive.size() >= c.route->edges.size()) return false;
  return std::equal(drive.begin(), drive.end(), c.route->edges.begin() + static_cast<std::ptrdiff_t>(c.on + 1));
}

// The route for a move of `c` along `drive`: its edge, the edges of `drive`, and
// (unless the last leads into a bay, where it parks) up to kStraightOn edges
// straight on, short of any bay; added to SUMO the first time, under a short id
// (SUMO finds routes by id in an ordered map).
const SumoWorld::MoveRoute& SumoWorld::move_route(const Car& c, const std::vector<std::string>& drive, bool bay) {
  std::string key = c.edge;
  for (const std::string& e : drive) key += '>' + e;
  if (const auto known = move_routes_.find(key); known != move_routes_.end()) return known->second;
  MoveRoute r{fmt::format("m{}", move_routes_.size()), {c.edge}};
  r.edges.insert(r.edges.end(), drive.begin(), drive.end());
  const std::vector<Position> cells = drive_cells(c);
  const Position last = cells.back();
  const Position before = cells[cells.size() - 2];
  const int dx = last.x - before.x, dy = last.y - before.y;
  const std::size_t most = r.edges.size() + kStraightOn;
  for (Position p = last; !bay && r.edges.size() < most;) {
    const Position q{p.x + dx, p.y + dy};
    if (!cells_.has_edge(p, q) || cells_.map().at(q).kind == CellKind::Bay) break;
    r.edges.push_back(edge_id(p, q));
    p = q;
  }
  api_.add_route(r.id, r.edges);
  return move_routes_.emplace(std::move(key), std::move(r)).first->second;
}

void SumoWorld::start_move_through(VehicleId v, Direction d, const std::vector<Direction>& then) {
  Car& c = car(v, "start_move_through");
  if (c.to || c.rolling) {
    throw std::logic_error(fmt::format("SumoWorld::start_move_through: {} is already moving", to_string(v)));
  }
  std::vector<Position> through;
  Position p = step(c.at, d);
  for (const Direction t : then) through.push_back(p = step(p, t));
  begin_move(v, c, d, std::move(through));
}

void SumoWorld::start_move(VehicleId v, Direction d) {
  Car& c = car(v, "start_move");
  if (c.to) throw std::logic_error(fmt::format("SumoWorld::start_move: {} is already moving", to_string(v)));
  const Position from = c.at;
  if (c.rolling) {
    // It passed `at` at speed: the move on is the next of its drive, which SUMO has.
    c.rolling = false;
    if (c.through.empty() || step(from, d) != c.through.front()) {
      throw std::logic_error(fmt::format("SumoWorld::start_move: {} drives through {}, not on to {}", to_string(v),
                                         to_string(from), to_string(step(from, d))));
    }
    c.to = c.through.front();
    c.through.erase(c.through.begin());
    c.edge = edge_id(from, *c.to);
    ++c.on;
    notify_depart(v, from, *c.to);
    return;
  }
  begin_move(v, c, d, {});
}

// A move from rest, to SUMO once it holds the vehicle (try_command).
void SumoWorld::begin_move(VehicleId v, Car& c, Direction d, std::vector<Position> through) {
  const Position from = c.at;
  c.through = std::move(through);
  c.to = step(from, d);
  c.command_pending = true;  // until SUMO has it
  // The car stays where it is in cars_ (a deque), which the call does not touch:
  // the thread that sends it does so beside the next step's events.
  to_sumo([this, v, car = &c] {
    if (!cells_.has_edge(car->at, *car->to)) {
      note_error(fmt::format("{}: no edge for the move {} -> {}", sumo_id(v), to_string(car->at), to_string(*car->to)));
    }
    car->command_pending = !try_command(v, *car);
    if (car->command_pending) pending_.push_back({v.value, car});
  });
  notify_depart(v, from, *c.to);
}

void SumoWorld::leave(VehicleId v) {
  Car& c = car(v, "leave");
  if (c.to) throw std::logic_error(fmt::format("SumoWorld::leave: {} is moving", to_string(v)));
  const Position at = c.at;
  c.present = false;
  to_sumo([this, v] { remove(v); });
  notify_leave(v, at);
}

void SumoWorld::remove(VehicleId v) {
  const std::string id = sumo_id(v);
  try {
    // Its stop ends first: SUMO warns of a vehicle removed while stopped ("aborts stop").
    api_.resume(id);
    api_.remove(id);
    oracle_.forget(id);  // gone from SUMO at once
  } catch (const std::exception& e) {
    note_error(fmt::format("{} cannot leave: {}", id, e.what()));
  }
  removed_.insert(id);
  replay_.left(v, session_->time_s());
}

// What SUMO is asked: at once, or, while the side thread's events run beside a
// step or anything they asked still waits, after what waits, before the next step.
void SumoWorld::to_sumo(std::function<void()> call) {
  if (deferring_ || !deferred_.empty()) {
    deferred_.push_back(std::move(call));
  } else {
    call();
  }
}

std::optional<VehiclePose> SumoWorld::pose(VehicleId v) const {
  if (v.value >= cars_.size() || !cars_[v.value].present) return std::nullopt;
  const Car& c = cars_[v.value];
  return VehiclePose{c.at, c.to};
}

// The moving vehicles that arrived in the step to `t_s`, in vehicle order (so that
// the events that follow do not depend on the order of SUMO's list): those SUMO
// says began their stop at the end of the granted edge, and the moves given up
// before this step.
std::vector<std::uint32_t> SumoWorld::arrived_now(double t_s, const StepNews& news) {
  std::vector<std::uint32_t> arrived;
  std::size_t keep = 0;  // given up at this very time: after the next step
  for (const auto& [i, at_s] : given_up_) {
    if (at_s >= t_s - 1e-9) {
      given_up_[keep++] = {i, at_s};
    } else if (cars_[i].present && cars_[i].to) {
      arrived.push_back(i);
    }
  }
  given_up_.resize(keep);
  for (const std::string& id : news.stops_started) {
    const std::optional<VehicleId> v = vehicle_of(id);
    if (!v || v->value >= cars_.size()) continue;
    const std::uint32_t i = v->value;
    Car& c = cars_[i];
    if (!c.present || !c.to || c.command_pending) continue;
    try {
      if (api_.road(id) != c.edge) continue;
    } catch (const std::exception& e) {
      note_error(fmt::format("{} is lost: {}", id, e.what()));
      continue;
    }
    arrived.push_back(i);
    c.stop_reported = true;  // SUMO says it stands: the next command need not ask
  }
  std::sort(arrived.begin(), arrived.end());
  arrived.erase(std::unique(arrived.begin(), arrived.end()), arrived.end());
  return arrived;
}

// Cars driving through that have left the edge into the cell they were entering:
// each such pass is an arrival there, and the vehicle carries on at once along its
// drive (start_move, from the arrival's observers), in vehicle order.
void SumoWorld::note_passes() {
  if (driving_through_.empty()) return;
  std::sort(driving_through_.begin(), driving_through_.end());
  std::size_t keep = 0;  // those with cells still to pass
  for (const std::uint32_t i : driving_through_) {
    Car& c = cars_[i];
    while (c.present && c.to && !c.through.empty() && !c.command_pending && passed(sumo_id(VehicleId{i}), c)) {
      const Position from = c.at;
      c.at = *c.to;
      c.to.reset();
      c.rolling = true;
      notify_arrive(VehicleId{i}, from, c.at);
      if (c.rolling) {  // nobody carried on: SUMO drives it on to its stop regardless
        c.rolling = false;
        note_error(fmt::format("{} did not carry on through {}", sumo_id(VehicleId{i}), to_string(c.at)));
        c.through.clear();
      }
    }
    if (c.present && !c.through.empty()) driving_through_[keep++] = i;
  }
  driving_through_.resize(keep);
}

// Whether `c`, driving through, has left the edge into the cell it is entering:
// SUMO has it on a later edge of its route (afada's networks have no internal
// lanes, sumo_files/sumo_network.hpp, so a car is always on one of its edges).
bool SumoWorld::passed(const std::string& id, const Car& c) {
  std::string road;
  try {
    road = api_.road(id);
  } catch (const std::exception& e) {
    note_error(fmt::format("{} is lost: {}", id, e.what()));
    return false;
  }
  if (road == c.edge) return false;
  return c.route && std::find(c.route->edges.begin() + static_cast<std::ptrdiff_t>(c.on + 1), c.route->edges.end(),
                              road) != c.route->edges.end();
}

void SumoWorld::note_arrivals(double t_s, const StepNews& news) {
  for (const std::uint32_t i : arrived_now(t_s, news)) {
    Car& c = cars_[i];
    const Position from = c.at;
    c.at = *c.to;
    c.to.reset();
    c.stopped_since = t_s;
    notify_arrive(VehicleId{i}, from, c.at);
  }
}

// One SUMO step: the events up to SUMO's time, then the moves waiting for SUMO,
// the step, our oracle, the events of the step, and SUMO's news of arrivals. The
// events of (t, t + dt] see nothing of this step (its arrivals come after them),
// so with two threads they run beside it (step_beside). What they ask of SUMO
// waits, and what the arrivals and the events at t that follow ask waits behind it
// (to_sumo); all of it is sent in order before SUMO's next step, with SUMO at t, as
// the one-thread loop sends it, and beside the next step's events (it changes
// nothing they read).
void SumoWorld::run_until(EventQueue& queue, SimTime until) {
  sumo_thread_ = std::this_thread::get_id();
  const SimDuration dt = from_seconds(params_.step_s);
  using Share = StepProfiler::OutsideStep;
  profiler_.mark();
  // If anything throws, the run is over: nothing queued may be sent later.
  struct DropQueuedOnThrow {
    SumoWorld& world;
    int exceptions = std::uncaught_exceptions();
    ~DropQueuedOnThrow() {
      if (std::uncaught_exceptions() == exceptions) return;
      world.deferring_ = false;
      world.deferred_.clear();
    }
  } drop_queued_on_throw{*this};
  for (;;) {
    const SimTime sumo_now = from_seconds(session_->time_s());
    const SimTime next = sumo_now + dt;
    if (next > until) break;
    queue.run_until(sumo_now);
    profiler_.lap(&Share::events_s);
    const bool beside = side_ && queue.next_time(SimTime::max()) <= next;
    const StepNews news = beside ? step_beside(queue, next) : step_alone(queue, next);
    const double t = session_->time_s();
    note_passes();
    note_arrivals(t, news);
    after_step(t);
    profiler_.lap(&Share::arrivals_s);
  }
  send_deferred();
  profiler_.lap(&Share::sumo_commands_s);
  queue.run_until(until);
  profiler_.lap(&Share::events_s);
}

// The step to `next` with the events of the step on the side thread. The oracle
// reads SUMO as soon as it has stepped, still beside the events (they touch
// nothing it reads, and ask SUMO nothing).
StepNews SumoWorld::step_beside(EventQueue& queue, SimTime next) {
  const auto calls = std::exchange(deferred_, {});  // what the last step's events asked
  deferring_ = true;
  const double in_step_before = profiler_.in_step_s();
  double commands_s = 0.0, oracle_s = 0.0;
  StepNews news;
  side_->run([&queue, next] { queue.run_until(next); },
             [&] {
               const auto send0 = StepProfiler::Clock::now();
               for (const auto& call : calls) call();
               send_pending();
               commands_s = StepProfiler::seconds_since(send0);
               timed_step();
               const auto read0 = StepProfiler::Clock::now();
               news = read_step(next);
               oracle_s = StepProfiler::seconds_since(read0);
             });
  deferring_ = false;
  profiler_.beside_step(profiler_.in_step_s() - in_step_before, commands_s, oracle_s);
  return news;
}

// The step to `next`, then the events of the step, on this thread.
StepNews SumoWorld::step_alone(EventQueue& queue, SimTime next) {
  using Share = StepProfiler::OutsideStep;
  send_deferred();
  send_pending();
  profiler_.lap(&Share::sumo_commands_s);
  timed_step();
  profiler_.mark();
  StepNews news = read_step(next);
  profiler_.lap(&Share::oracle_s);
  queue.run_until(next);
  profiler_.lap(&Share::events_s);
  return news;
}

// What waits for SUMO (see to_sumo), when no hand-over follows to send it.
void SumoWorld::send_deferred() {
  for (const auto& call : std::exchange(deferred_, {})) call();  // they queue nothing (deferring_ is off)
}

// Right after SUMO's step to `next`: SUMO's news of the step, our oracle's check
// of it, and vehicles that left on their own.
StepNews SumoWorld::read_step(SimTime next) {
  const double t = session_->time_s();
  if (from_seconds(t) != next) {
    throw std::logic_error(fmt::format("SUMO stepped to {} s, not {} s", t, to_seconds(next)));
  }
  StepNews news{api_.departed(), api_.stops_started(), api_.stops_ended(), api_.arrived()};
  oracle_.check(t, news);
  // The vehicles in SUMO after the step: the oracle has a body for each (SUMO's
  // own count, Vehicle::getIDCount, walks every vehicle).
  vehicle_steps_ += oracle_.bodies_in_sumo();
  for (const std::string& id : news.arrived) {
    if (removed_.erase(id) > 0) continue;  // it left the system
    ++vanished_;                           // our vehicles never reach a route's end: they stop at the end of every drive
    note_error(fmt::format("{} left SUMO on its own", id));
  }
  return news;
}

// Moves waiting for SUMO to hold their vehicle, in vehicle order.
void SumoWorld::send_pending() {
  std::sort(pending_.begin(), pending_.end());
  std::size_t keep = 0;  // those still waiting, compacted in place (try_command never adds to pending_)
  for (const auto& [i, car] : pending_) {
    car->command_pending = !try_command(VehicleId{i}, *car);
    if (car->command_pending) pending_[keep++] = {i, car};
  }
  pending_.resize(keep);
}

void SumoWorld::timed_step() {
  profiler_.time_step([this] { session_->step(); });
  ++steps_;
}

void SumoWorld::begin_scenario() {
  const double t = session_->time_s();
  profiler_.begin_scenario(t);
  view_.begin_scenario(t);
}

void SumoWorld::after_step(double t_s) {
  view_.after_step(t_s);
  replay_.ended_at(t_s);
  profiler_.pace(t_s);
}

}  // namespace afada::sumo
