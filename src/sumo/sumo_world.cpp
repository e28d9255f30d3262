#include "sumo/sumo_world.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "sumo_files/sumo_network.hpp"

namespace afada::sumo {

namespace {
constexpr const char* kType = "afada";
}  // namespace

double move_time_bound_s(const SumoWorldParams& p) {
  const double s = p.cell_size_m, v = p.max_speed_mps, a = p.accel, b = p.decel;
  // Rest to rest over s: triangular if v is never reached, else trapezoidal.
  const double ramps = v * v / (2 * a) + v * v / (2 * b);
  const double t = s < ramps ? std::sqrt(2 * s * (a + b) / (a * b)) : s / v + v / (2 * a) + v / (2 * b);
  return 1.25 * t + 2 * p.step_s;
}

bool reads_less_than_an_edge_apart(const SumoWorldParams& p) { return p.max_speed_mps * p.step_s < p.length_m; }

std::string SumoWorld::sumo_id(VehicleId v) { return fmt::format("v{}", v.value); }

std::optional<VehicleId> SumoWorld::vehicle_of(const std::string& id) {
  std::uint32_t i = 0;
  const char* end = id.data() + id.size();
  if (id.size() < 2 || id[0] != 'v' || std::from_chars(id.data() + 1, end, i).ptr != end) return std::nullopt;
  return VehicleId{i};
}

SumoWorld::SumoWorld(const GridMap& map, const SumoWorldParams& params)
    : params_(params), cells_(map, params.added_cells) {
  if (!(params.length_m > 0.0 && params.length_m < params.cell_size_m / 2)) {  // at rest within its cell
    throw std::invalid_argument(
        fmt::format("SumoWorld: a vehicle of {} m does not fit half a {} m cell", params.length_m, params.cell_size_m));
  }
  std::vector<std::string> args{"-n",
                                params.net_file.string(),
                                "--step-length",
                                fmt::format("{}", params.step_s),
                                "--collision.action",
                                "warn",
                                "--collision.check-junctions",
                                "true",
                                "--no-warnings",
                                "false"};
  if (params.output_dir) {
    const auto out = [&](const char* name) { return (*params.output_dir / name).string(); };
    if (params.fcd_period_s > 0.0) {  // the summary, too, walks every vehicle at every step it writes
      const std::string period = fmt::format("{}", params.fcd_period_s);
      args.insert(args.end(), {"--device.fcd.period", period, "--summary-output.period", period});
    }
    args.insert(args.end(), {"--fcd-output", out("fcd.xml"), "--tripinfo-output", out("tripinfo.xml"),
                             "--tripinfo-output.write-unfinished", "true", "--summary-output", out("summary.xml"),
                             "--statistic-output", out("statistics.xml"), "--collision-output", out("collisions.xml")});
  }
  session_ = std::make_unique<SumoSession>(args, params.session);
  if (params.two_threads) side_ = std::make_unique<SideThread>();
  api_ = &session_->api();
  covered_by_.resize(static_cast<std::size_t>(map.width()) * map.height());
  api_->add_type({kType, params.length_m, 0.0, params.max_speed_mps, params.accel, params.decel, 0.0});
}

SumoWorld::~SumoWorld() = default;

double SumoWorld::sumo_time_s() const {
  beside_step_check("sumo_time_s");
  return session_->time_s();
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

// Whether the network has the edge from -> to (it has one for each allowed move).
bool SumoWorld::has_edge(Position from, Position to) const {
  for (Direction d : kDirections) {
    if (step(from, d) == to) return cells_.can_move(from, d);
  }
  return false;
}

// A vehicle at rest on a cell stands at the end of an edge into its junction.
std::optional<std::string> SumoWorld::edge_into(Position cell) const {
  for (Direction d : kDirections) {
    const Position from = step(cell, d);
    if (cells_.can_move(from, opposite(d))) return edge_id(from, cell);
  }
  return std::nullopt;
}

void SumoWorld::enter(VehicleId v, Position at) {
  if (v.value < cars_.size() && cars_[v.value].present) {
    throw std::logic_error(fmt::format("SumoWorld::enter: {} is already in the world", to_string(v)));
  }
  while (cars_.size() <= v.value) cars_.emplace_back();  // a deque: the cars in it stay where they are
  const auto edge = edge_into(at);
  if (!edge) throw std::logic_error(fmt::format("SumoWorld::enter: no edge leads into {}", to_string(at)));
  Car& c = cars_[v.value] = Car{};
  c.present = true;
  c.at = at;
  c.edge = *edge;
  to_sumo([this, v, at, edge = *edge] {
    if (traces_.size() <= v.value) traces_.resize(v.value + 1);
    const bool in_bay = cells_.map().at(at).kind == CellKind::Bay;  // placed in a bay: parked off the lane
    traces_[v.value] = Trace{session_->time_s(), {edge}, {}, std::nullopt, {in_bay}};
    const std::string id = sumo_id(v);
    const std::string route = fmt::format("r{}", routes_++);
    try {
      api_->add_route(route, {edge});
      api_->add_vehicle(id, route, kType, params_.cell_size_m);
      api_->set_stop(id, edge, params_.cell_size_m, in_bay);
    } catch (const std::exception& e) {
      note_error(fmt::format("{} cannot enter at {}: {}", id, to_string(at), e.what()));
    }
  });
  notify_enter(v, at);
}

// Sends the move to SUMO once the vehicle is stopped: a stop at the end of the
// granted edge, and the stop it stands at is resumed. Its route goes on to the
// granted edge, the one it had if that did (a move straight on), else a new one.
// Beyond its stop a route changes nothing SUMO does (the replay, whose routes are
// whole, reproduces the run), and it saves a command on most moves.
bool SumoWorld::try_command(VehicleId v, Car& c) {
  beside_step_check("try_command");
  const std::string id = sumo_id(v);
  const std::string next = edge_id(c.at, *c.to);
  try {
    if (!c.stop_reported && (api_->stop_state(id) & 1) == 0) return false;  // not stopped yet (just inserted)
    const double now = session_->time_s();
    if (!c.stopped_since) c.stopped_since = now;
    if (now <= *c.stopped_since + 1e-9) return false;  // stopped this very step: held one step
    // Parked off the aisle's lanes in a bay (a move off the floor, which SUMO
    // refuses below, has no cell to look at).
    const bool bay = cells_.map().has_cell(*c.to) && cells_.map().at(*c.to).kind == CellKind::Bay;
    if (c.route && c.on + 1 < c.route->edges.size() && c.route->edges[c.on + 1] == next) {
      ++c.on;  // its route goes on there already
    } else {
      c.route = &move_route(c, next, bay);
      c.on = 1;
      api_->set_route_id(id, c.route->id);
      ++routes_set_;
    }
    api_->set_stop(id, next, params_.cell_size_m, bay);
    api_->resume(id);
    // Read from the next step on (SUMO does not list a resumed stop as ended); it
    // was stopped, so at rest now.
    read_again(slot_of(id), now);
    traces_[v.value].released_s.push_back(session_->time_s());
    traces_[v.value].edges.push_back(next);
    traces_[v.value].parking.push_back(bay);
  } catch (const std::exception& e) {
    note_error(fmt::format("{} cannot move {} -> {}: {}", id, to_string(c.at), to_string(*c.to), e.what()));
    // Given up: SUMO will not report a stop for this move, so the world reports its
    // arrival after the next step all the same, and the monitors judge it. Whatever
    // route SUMO has now, the next move sets a new one.
    given_up_.push_back({v.value, session_->time_s()});
    c.route = nullptr;
    c.stop_reported = false;
    return true;
  }
  c.edge = next;
  c.stopped_since.reset();
  c.stop_reported = false;
  return true;
}

// The route for a move of `c` onto `next`: its edge, `next`, and (unless `next`
// leads into a bay, where it parks) up to kStraightOn edges straight on, short of
// any bay; added to SUMO the first time, under a short id (SUMO finds routes by id
// in an ordered map).
const SumoWorld::MoveRoute& SumoWorld::move_route(const Car& c, const std::string& next, bool bay) {
  std::string pair = c.edge + '>' + next;
  if (const auto known = move_routes_.find(pair); known != move_routes_.end()) return known->second;
  MoveRoute r{fmt::format("m{}", move_routes_.size()), {c.edge, next}};
  const int dx = c.to->x - c.at.x, dy = c.to->y - c.at.y;
  for (Position p = *c.to; !bay && r.edges.size() < 2 + kStraightOn;) {
    const Position q{p.x + dx, p.y + dy};
    if (!has_edge(p, q) || cells_.map().at(q).kind == CellKind::Bay) break;
    r.edges.push_back(edge_id(p, q));
    p = q;
  }
  api_->add_route(r.id, r.edges);
  return move_routes_.emplace(std::move(pair), std::move(r)).first->second;
}

void SumoWorld::start_move(VehicleId v, Direction d) {
  Car& c = car(v, "start_move");
  if (c.to) throw std::logic_error(fmt::format("SumoWorld::start_move: {} is already moving", to_string(v)));
  const Position from = c.at;
  c.to = step(from, d);
  c.command_pending = true;  // until SUMO has it
  // The car stays where it is in cars_ (a deque), which the call does not touch:
  // the thread that sends it does so beside the next step's events.
  to_sumo([this, v, car = &c] {
    if (!has_edge(car->at, *car->to)) {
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
  to_sumo([this, v] {
    const std::string id = sumo_id(v);
    try {
      // Its stop ends first: SUMO warns of a vehicle removed while stopped ("aborts stop").
      api_->resume(id);
      api_->remove(id);
      forget_body(id);  // gone from SUMO at once
    } catch (const std::exception& e) {
      note_error(fmt::format("{} cannot leave: {}", id, e.what()));
    }
    removed_.insert(id);
    traces_[v.value].left_s = session_->time_s();
  });
  notify_leave(v, at);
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

// Bodies by slot: the vehicles we gave SUMO ("v3") at their number, any other id
// SUMO might report in a table of its own (the oracle reads whatever SUMO has).
std::uint32_t SumoWorld::slot_of(const std::string& id) {
  if (!foreign_slots_.empty()) {  // an id once foreign stays so
    if (const auto it = foreign_slots_.find(id); it != foreign_slots_.end()) return it->second;
  }
  const std::optional<VehicleId> v = vehicle_of(id);
  const bool canonical = id.size() == 2 || id[1] != '0';  // "v3", not "v03"
  std::uint32_t slot = 0;
  if (v && canonical && v->value < traces_.size()) {  // a trace for each vehicle given to SUMO
    slot = v->value;
    if (bodies_.size() <= slot) bodies_.resize(slot + 1);
  } else {
    slot = kForeignSlot + static_cast<std::uint32_t>(foreign_bodies_.size());
    foreign_slots_.emplace(id, slot);
    foreign_bodies_.emplace_back();
  }
  Body& b = body(slot);
  if (b.id.empty()) b.id = id;
  return slot;
}

SumoWorld::Body& SumoWorld::body(std::uint32_t slot) {
  return slot < kForeignSlot ? bodies_[slot] : foreign_bodies_[slot - kForeignSlot];
}

void SumoWorld::read_again(std::uint32_t slot, std::optional<double> rest_s) {
  Body& b = body(slot);
  b.moving = true;
  b.read_at_s = 0.0;
  b.rest_s = rest_s;
  if (!b.listed) moving_.push_back(slot);
  b.listed = true;
}

// The earliest step after `t_s` at which a body could have gone `gap_m` further:
// SUMO drives it no faster than its type's top speed, and (its car-following
// model, with the Euler update) gains at most `accel * dt` of speed a step, so a
// body at rest at `rest_s` has after k steps a speed of at most k * accel * dt and
// moves at most that times dt in its k-th step. Without a time of rest, the top
// speed alone bounds it.
double SumoWorld::next_read_s(double t_s, std::optional<double> rest_s, double gap_m) const {
  const double dt = params_.step_s;
  const double top = params_.max_speed_mps;
  if (!rest_s) return t_s + std::max(0.0, gap_m) / top - 1e-6;
  // Steps since rest (rounded up: a speed bound may be high, never low).
  const auto since = static_cast<std::int64_t>(std::ceil(std::max(0.0, t_s - *rest_s) / dt - 1e-6));
  const double gain = params_.accel * dt;
  double covered = 0.0;
  std::int64_t k = 0;  // steps after t_s: a few dozen at most (a cell and a half)
  while (covered < gap_m - 1e-9) {
    ++k;
    covered += std::min(top, static_cast<double>(since + k) * gain) * dt;
  }
  return t_s + static_cast<double>(k) * dt - 1e-6;
}

// The body in `slot` now covers `cells`: who covers each cell, and which cells are
// covered twice, follow.
void SumoWorld::cover(std::uint32_t slot, std::array<int, 2> cells) {
  Body& b = body(slot);
  if (!b.in_sumo) ++bodies_in_sumo_;
  b.in_sumo = true;
  if (b.cells == cells) return;
  for (const int cell : b.cells) {
    if (cell < 0) continue;
    std::vector<std::uint32_t>& slots = covered_by_[cell];
    slots.erase(std::remove(slots.begin(), slots.end(), slot), slots.end());
    if (slots.size() < 2) crowded_.erase(cell);
  }
  b.cells = cells;
  for (const int cell : b.cells) {
    if (cell < 0) continue;
    std::vector<std::uint32_t>& slots = covered_by_[cell];
    slots.push_back(slot);
    if (slots.size() >= 2) crowded_.insert(cell);
  }
}

void SumoWorld::forget_body(const std::string& id) {
  const std::uint32_t slot = slot_of(id);
  Body& b = body(slot);
  b.moving = false;
  b.edge.reset();  // should it come back (SUMO inserts it again), it is read afresh
  if (!b.in_sumo) return;
  cover(slot, {-1, -1});
  b.in_sumo = false;
  --bodies_in_sumo_;
}

// The cells each vehicle's body covers, from SUMO alone: on edge a->b with its front
// at p, the body [p - length, p] covers a while it reaches below the middle of the
// edge (the cells' border) and b once the front is past it. A vehicle SUMO holds at
// a stop does not move, so only the others are read again: those SUMO inserted or
// ended a stop for, and those we resumed, until SUMO says they began a stop (read
// once more then, at rest); and each of those only from the step at which it
// could have reached the next place where its cover changes.
void SumoWorld::check_footprints(double t_s, const StepNews& news) {
  for (const std::string& id : news.arrived) forget_body(id);
  // Ours enter at speed 0, and a stop ends at rest; either may have set off within
  // the step just made, so each counts as at rest from the step's start.
  const double step_start_s = t_s - params_.step_s;
  for (const std::string& id : news.departed) {
    const std::uint32_t slot = slot_of(id);
    read_again(slot, slot < kForeignSlot ? std::optional<double>(step_start_s) : std::nullopt);
  }
  for (const std::string& id : news.stops_ended) read_again(slot_of(id), step_start_s);
  const double half = params_.cell_size_m / 2.0;
  const int width = cells_.map().width();
  // Reads a body; returns when it must be read again. Its cover changes only where
  // its front passes half the edge or half plus its length, here or on the next
  // edge (every edge is one cell long, and a body shorter than half a cell covers
  // the same cell on both sides of the junction), and SUMO drives it no faster
  // than its type's top speed and speeds it up no faster than its acceleration
  // (next_read_s): before it could have got there, nothing can have changed. A
  // stop it reaches is read in any case. A body of ours read while it moves, no
  // further back on its lane than at its last read, is on the same edge if reads
  // come close enough (reads_less_than_an_edge_apart).
  const bool same_edge_if_further = reads_less_than_an_edge_apart(params_);
  const auto read = [&](std::uint32_t slot, bool was_moving) {
    Body& b = body(slot);
    const std::string& id = b.id;
    std::array<int, 2> cells{-1, -1};
    double read_at_s = t_s;  // the next step, if not sooner known
    const std::optional<double> on_lane = api_->lane_position(id);
    std::optional<std::pair<Position, Position>> e;
    if (same_edge_if_further && was_moving && b.edge && on_lane && *on_lane >= b.front_m) {
      e = b.edge;
    } else {
      e = parse_edge_id(api_->road(id));
      if (e && !has_edge(e->first, e->second)) e.reset();  // not a cell edge (cannot happen without internal links)
    }
    // Parked off the lane, SUMO has no lane position for it: it stands where its stop ends.
    const std::optional<double> front = on_lane ? on_lane : api_->stop_end(id);
    b.edge.reset();
    if (e) {
      if (on_lane && slot < kForeignSlot) {
        b.edge = e;
        b.front_m = *on_lane;
      }
      const auto [from, to] = *e;
      if (front && *front - params_.length_m < half) cells[0] = from.y * width + from.x;
      if (front && *front > half) cells[1] = to.y * width + to.x;
      if (front) {
        double gap = params_.cell_size_m + half - *front;
        for (const double mark : {half, half + params_.length_m}) {
          if (mark >= *front) gap = std::min(gap, mark - *front);
        }
        read_at_s = next_read_s(t_s, b.rest_s, gap);
      }
    }
    cover(slot, cells);
    return read_at_s;
  };
  for (const std::string& id : news.stops_started) {
    const std::uint32_t slot = slot_of(id);
    Body& b = body(slot);
    if (!b.moving && !b.in_sumo) continue;  // removed in the same step
    const bool was_moving = b.moving;       // else SUMO began a stop for a body it was to hold: read in full
    b.moving = false;
    read(slot, was_moving);
  }
  for (const std::uint32_t slot : moving_) {
    Body& b = body(slot);
    if (b.moving && t_s + 1e-9 >= b.read_at_s) b.read_at_s = read(slot, true);
  }
  std::erase_if(moving_, [this](std::uint32_t slot) {  // those that stopped leave the list
    Body& b = body(slot);
    b.listed = b.moving;
    return !b.moving;
  });
  // The pairs that share a cell now, and those that did not before.
  std::set<std::pair<std::pair<std::string, std::string>, Position>> now;
  for (const int c : crowded_) {
    std::vector<std::string> ids;
    for (const std::uint32_t slot : covered_by_[c]) ids.push_back(body(slot).id);
    std::sort(ids.begin(), ids.end());
    const Position cell{c % width, c / width};
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = i + 1; j < ids.size(); ++j) {
        const auto key = std::pair{std::pair{ids[i], ids[j]}, cell};
        now.insert(key);
        if (overlapping_.count(key) == 0) overlaps_.push_back({t_s, cell, ids[i], ids[j]});
      }
    }
  }
  overlapping_ = std::move(now);
}

// A moving vehicle has arrived when SUMO says it began its stop at the end of the
// granted edge. In vehicle order, so that the events that follow do not depend on
// the order of SUMO's list.
void SumoWorld::note_arrivals(double t_s, const StepNews& news) {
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
      if (api_->road(id) != c.edge) continue;
    } catch (const std::exception& e) {
      note_error(fmt::format("{} is lost: {}", id, e.what()));
      continue;
    }
    arrived.push_back(i);
    c.stop_reported = true;  // SUMO says it stands: the next command need not ask
  }
  std::sort(arrived.begin(), arrived.end());
  arrived.erase(std::unique(arrived.begin(), arrived.end()), arrived.end());
  for (const std::uint32_t i : arrived) {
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
// so with two threads they run beside it. What they ask of SUMO waits, and what
// the arrivals and the events at t that follow ask waits behind it (to_sumo); all
// of it is sent in order before SUMO's next step, with SUMO at t, as the one-thread
// loop sends it, and beside the next step's events (it changes nothing they read).
void SumoWorld::run_until(EventQueue& queue, SimTime until) {
  sumo_thread_ = std::this_thread::get_id();
  const SimDuration dt = from_seconds(params_.step_s);
  using Clock = std::chrono::steady_clock;
  auto mark = Clock::now();
  const auto lap = [&mark](double& into) {  // charges the time since the last lap to `into`
    const auto now = Clock::now();
    into += std::chrono::duration<double>(now - mark).count();
    mark = now;
  };
  const auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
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
    lap(outside_.events_s);
    StepNews news;
    const bool beside = side_ && queue.next_time(SimTime::max()) <= next;
    if (beside) {
      const auto calls = std::exchange(deferred_, {});  // what the last step's events asked
      deferring_ = true;
      const double in_step_before = wall_in_step_s_;
      double commands_s = 0.0, oracle_s = 0.0;
      // The oracle reads SUMO as soon as it has stepped, still beside the events
      // (they touch nothing it reads, and ask SUMO nothing).
      side_->run([&queue, next] { queue.run_until(next); },
                 [&] {
                   const auto send0 = Clock::now();
                   for (const auto& call : calls) call();
                   send_pending();
                   commands_s = seconds_since(send0);
                   timed_step();
                   const auto read0 = Clock::now();
                   news = read_step(next);
                   oracle_s = seconds_since(read0);
                 });
      deferring_ = false;
      // The hand-over took the commands', the step's and the oracle's time, then
      // whatever the events took longer.
      double both = 0.0;
      lap(both);
      outside_.sumo_commands_s += commands_s;
      outside_.oracle_s += oracle_s;
      outside_.waiting_s += std::max(0.0, both - (wall_in_step_s_ - in_step_before) - commands_s - oracle_s);
    } else {
      send_deferred();
      send_pending();
      lap(outside_.sumo_commands_s);
      timed_step();
      mark = Clock::now();
      news = read_step(next);
      lap(outside_.oracle_s);
      queue.run_until(next);
      lap(outside_.events_s);
    }
    const double t = session_->time_s();
    note_arrivals(t, news);
    after_step(t);
    lap(outside_.arrivals_s);
  }
  send_deferred();
  lap(outside_.sumo_commands_s);
  queue.run_until(until);
  lap(outside_.events_s);
}

// What waits for SUMO (see to_sumo), when no hand-over follows to send it.
void SumoWorld::send_deferred() {
  for (const auto& call : std::exchange(deferred_, {})) call();  // they queue nothing (deferring_ is off)
}

// Our oracle, right after SUMO's step to `next`: SUMO's news of the step, the
// bodies' footprints, SUMO's own collisions, and vehicles that left on their own.
SumoWorld::StepNews SumoWorld::read_step(SimTime next) {
  const double t = session_->time_s();
  if (from_seconds(t) != next) {
    throw std::logic_error(fmt::format("SUMO stepped to {} s, not {} s", t, to_seconds(next)));
  }
  StepNews news{api_->departed(), api_->stops_started(), api_->stops_ended(), api_->arrived()};
  check_footprints(t, news);
  // The vehicles in SUMO after the step: the oracle has a body for each (SUMO's
  // own count, Vehicle::getIDCount, walks every vehicle).
  vehicle_steps_ += bodies_in_sumo_;
  sumo_collisions_ += api_->colliding().size() / 2;
  for (const std::string& id : news.arrived) {
    if (removed_.erase(id) > 0) continue;  // it left the system
    ++vanished_;                           // our vehicles never reach a route's end: they stop at the end of every move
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
  const auto wall0 = std::chrono::steady_clock::now();
  session_->step();
  wall_in_step_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  ++steps_;
}

void SumoWorld::begin_scenario() {
  scenario_begun_ = true;
  begun_sumo_s_ = session_->time_s();
  begun_wall_ = std::chrono::steady_clock::now();
  in_step_at_begin_s_ = wall_in_step_s_;
  if (frames_.every_s > 0.0) next_frame_s_ = session_->time_s();
}

void SumoWorld::paint_cells(std::function<Rgba(Position)> colour_of) {
  colour_of_ = std::move(colour_of);
  const GridMap& map = cells_.map();
  const double s = params_.cell_size_m, half = 0.4 * s;  // the roads show between neighbours
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!cells_.has(p)) continue;
      const double cx = x * s, cy = (map.height() - 1 - y) * s;  // the junction (sumo_network.cpp)
      PaintedCell cell{p, fmt::format("cell_{}_{}", x, y), colour_of_(p)};
      try {
        api_->add_polygon(
            cell.polygon,
            {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}},
            cell.colour, 50);  // over the roads, under the vehicles
      } catch (const std::exception& e) {
        note_error(fmt::format("cannot draw {}: {}", to_string(p), e.what()));
        continue;
      }
      painted_.push_back(std::move(cell));
    }
  }
}

void SumoWorld::take_frames(const FrameOptions& frames) {
  if (!(frames.every_s > 0.0)) throw std::invalid_argument("SumoWorld::take_frames: every_s must be > 0");
  frames_ = frames;
  std::filesystem::create_directories(frames_.dir);
  try {
    api_->set_scheme("real world");
  } catch (const std::exception& e) {
    note_error(fmt::format("no sumo-gui view for frames: {}", e.what()));
  }
  if (scenario_begun_) next_frame_s_ = session_->time_s();
}

void SumoWorld::after_step(double t_s) {
  for (PaintedCell& cell : painted_) {
    const Rgba now = colour_of_(cell.cell);
    if (now == cell.colour) continue;
    cell.colour = now;
    try {
      api_->set_polygon_colour(cell.polygon, now);
    } catch (const std::exception& e) {
      note_error(fmt::format("cannot colour {}: {}", to_string(cell.cell), e.what()));
    }
  }
  if (next_frame_s_ && t_s + 1e-9 >= *next_frame_s_) {
    try {
      // sumo-gui saves it when it next draws the view, at the end of the next step.
      api_->screenshot((frames_.dir / fmt::format("frame_{:05d}.png", frames_taken_)).string(), frames_.width,
                       frames_.height);
      ++frames_taken_;
    } catch (const std::exception& e) {
      note_error(fmt::format("no screenshot: {}", e.what()));
      next_frame_s_.reset();  // one message, not one per frame
      return;
    }
    *next_frame_s_ += frames_.every_s;
  }
  if (params_.realtime > 0.0 && scenario_begun_) {
    std::this_thread::sleep_until(begun_wall_ +
                                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>((t_s - begun_sumo_s_) / params_.realtime)));
  }
}

void SumoWorld::write_replay(const std::filesystem::path& dir, const std::string& net_file_name) const {
  const double s = params_.cell_size_m;
  const double step = params_.step_s;
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < traces_.size(); ++i) {
    if (!traces_[i].edges.empty()) order.push_back(i);
  }
  // SUMO wants vehicles sorted by departure.
  std::stable_sort(order.begin(), order.end(),
                   [this](std::size_t a, std::size_t b) { return traces_[a].depart_s < traces_[b].depart_s; });
  std::string routes = "<!-- afada replay: each vehicle's cells as stops, released when the run released them -->\n";
  routes += "<routes>\n";
  routes += fmt::format(
      R"(    <vType id="{}" length="{:.2f}" minGap="0" maxSpeed="{:.2f}" accel="{:.2f}" decel="{:.2f}" speedDev="0"/>)",
      kType, params_.length_m, params_.max_speed_mps, params_.accel, params_.decel);
  routes += "\n";
  for (std::size_t i : order) {
    const Trace& t = traces_[i];
    routes += fmt::format(
        R"(    <vehicle id="{}" type="{}" depart="{:.2f}" departLane="0" departPos="{:.2f}" departSpeed="0">)",
        sumo_id(VehicleId{static_cast<std::uint32_t>(i)}), kType, t.depart_s, s);
    routes += fmt::format("\n        <route edges=\"{}\"/>\n", fmt::join(t.edges, " "));
    for (std::size_t k = 0; k < t.edges.size(); ++k) {
      // A stop released by a resume sent at SUMO time T ends in the step from T
      // on; in a route file that is `until` one step earlier. A parking stop's
      // vehicle takes a step more to get back onto its lane after a resume.
      std::optional<double> until;
      if (k < t.released_s.size()) until = t.released_s[k] - (t.parking[k] ? 0.0 : step);
      if (k + 1 == t.edges.size() && t.left_s) until = t.left_s;
      routes += fmt::format(R"(        <stop lane="{}_0" endPos="{:.2f}"{})", t.edges[k], s,
                            t.parking[k] ? R"( parking="true")" : "");
      routes +=
          until ? fmt::format(R"( until="{:.2f}"/>)", std::max(0.0, *until)) : std::string(R"( duration="1e9"/>)");
      routes += "\n";
    }
    routes += "    </vehicle>\n";
  }
  routes += "</routes>\n";
  const std::string config = fmt::format(
      "<!-- afada replay: sumo-gui -c replay.sumocfg (no afada code needed) -->\n"
      "<configuration>\n"
      "    <input>\n"
      "        <net-file value=\"{}\"/>\n"
      "        <route-files value=\"replay.rou.xml\"/>\n"
      "        <gui-settings-file value=\"replay.gui.xml\"/>\n"
      "    </input>\n"
      "    <time>\n"
      "        <step-length value=\"{}\"/>\n"
      "        <end value=\"{:.2f}\"/>\n"
      "    </time>\n"
      "    <processing>\n"
      "        <time-to-teleport value=\"-1\"/>\n"
      "        <collision.action value=\"warn\"/>\n"
      "    </processing>\n"
      "</configuration>\n",
      net_file_name, step, session_->time_s());
  const std::string gui =
      "<viewsettings>\n"
      "    <scheme name=\"real world\"/>\n"
      "    <delay value=\"100\"/>\n"
      "</viewsettings>\n";
  for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"replay.rou.xml", routes},
                                   {"replay.sumocfg", config},
                                   {"replay.gui.xml", gui}}) {
    std::ofstream out(dir / name, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error(fmt::format("cannot write {}", (dir / name).string()));
  }
}

}  // namespace afada::sumo
