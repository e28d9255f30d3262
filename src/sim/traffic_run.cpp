#include "sim/traffic_run.hpp"

#include <algorithm>

#include "core/topology.hpp"
#include "monitors/convergence_tracker.hpp"

namespace afada {

namespace {

FloorTruth floor_of(const CellNetwork& net) {
  const GridMap& map = net.map();
  return {[&net, &map](Position p) { return map.inside(p) && net.is_present(map.id_of(p)); },
          [&net, &map](Position p) { return map.inside(p) && net.is_crashed(map.id_of(p)); }};
}

// The cells a vehicle at `start` can reach and come back from, in map order.
std::vector<CellId> mutually_reachable(const GridMap& map, Position start) {
  const Topology topology(map);
  const auto source = static_cast<std::uint32_t>(topology.vertex_of(map.id_of(start)));
  std::vector<std::int32_t> there(topology.vertex_count(), -1), back(topology.vertex_count(), -1);
  std::vector<std::uint32_t> queue(topology.vertex_count());
  topology.hops_from_vertex(source, there, queue);
  topology.hops_to_vertex(source, back, queue);
  std::vector<CellId> out;
  for (std::uint32_t v = 0; v < topology.vertex_count(); ++v) {
    if (there[v] >= 0 && back[v] >= 0) out.push_back(topology.cell_of(v));
  }
  std::sort(out.begin(), out.end(), [](CellId a, CellId b) { return a.value < b.value; });
  return out;
}

}  // namespace

TrafficRun::TrafficRun(Scenario scenario, const WorldFactory& make_world)
    : scenario_(std::move(scenario)),
      network_(scenario_.map, scenario_.network, queue_),
      world_(make_world ? make_world(queue_, scenario_) : std::make_unique<GridWorld>(queue_, scenario_.world)),
      safety_(scenario_.map, queue_, floor_of(network_)),
      deadlock_(queue_),
      departed_at_(scenario_.vehicles.size(), 0.0),
      moving_(scenario_.vehicles.size()),
      finished_noted_(scenario_.vehicles.size(), false) {
  // The monitors hear every event first, then the log, then the floor's sensors.
  world_->add_observer(safety_);
  world_->add_observer(deadlock_);
  world_->add_observer(*this);
  network_.attach_world(*world_);
}

TrafficRun::~TrafficRun() = default;

// Routing runs on its own until every table is correct (judged by the outside
// checker, which the cells never see), or for the scenario's fixed warm-up.
void TrafficRun::warm_up() {
  network_.boot();
  ConvergenceTracker tracker(network_);
  tracker.topology_changed();
  if (scenario_.warmup_s) {
    world_->run_until(queue_, from_seconds(*scenario_.warmup_s));
    tracker.topology_changed();  // a full check of the tables as they stand
    warmup_converged_ = tracker.converged();
  } else {
    network_.set_table_observer([&tracker](CellId c, SimTime at) { tracker.table_changed(c, at); });
    const auto& p = scenario_.network;
    const double cap = p.heartbeat_timeout_s + (4.0 * network_.max_diameter() + 20.0) * p.routing_period_s /
                                                   (1.0 - std::min(p.channel.loss, 0.9));
    const SimDuration slice = from_seconds(p.routing_period_s);
    while (!tracker.converged() && to_seconds(queue_.now()) < cap) world_->run_until(queue_, queue_.now() + slice);
    warmup_converged_ = tracker.converged();
    network_.set_table_observer({});
  }
  warmup_s_ = to_seconds(queue_.now());
}

void TrafficRun::start_vehicles() {
  const GridMap& map = scenario_.map;
  const SimTime t0 = queue_.now();
  for (std::size_t i = 0; i < scenario_.vehicles.size(); ++i) {
    const VehicleSpec& spec = scenario_.vehicles[i];
    const VehicleId id{static_cast<std::uint32_t>(i)};
    const SimTime at = t0 + from_seconds(spec.enter_s);
    if (scenario_.controller == Controller::SelfNav) {
      self_nav_.push_back(std::make_unique<SelfNavVehicle>(id, map, *world_, queue_, floor_of(network_),
                                                           spec.destinations, SelfNavParams{}));
      SelfNavVehicle* v = self_nav_.back().get();
      queue_.schedule_at(at, [v, spec] { v->start(spec.start); });
      continue;
    }
    std::vector<CellId> goals;
    for (Position p : spec.destinations) goals.push_back(map.id_of(p));
    GuidedVehicleParams params = scenario_.vehicle;
    params.any_order = spec.any_order;
    params.leave_at_end = spec.leave_at_end;
    params.dwell_s = spec.dwell_s;
    params.any_one = spec.any_one;
    params.seek = spec.park;
    auto sight = [this, entry = spec.start](VehicleId v, std::optional<Direction> d) {
      const auto pose = world_->pose(v);
      if (!pose && d) return false;
      const Position q = d ? step(pose->at, *d) : entry;
      return scenario_.map.inside(q) && network_.is_live(scenario_.map.id_of(q));
    };
    guided_.push_back(
        std::make_unique<GuidedVehicle>(id, *world_, network_, queue_, sight, goals, params, scenario_.seed));
    GuidedVehicle* v = guided_.back().get();
    const auto k = static_cast<std::uint32_t>(guided_.size() - 1);
    ++not_started_;
    if (spec.lifelong) v->set_next_goal(next_goal_for(i));
    v->set_wait_observer([this](VehicleId who, std::optional<Direction> d) {
      const auto pose = world_->pose(who);
      deadlock_.set_wanted(who, pose && d ? std::optional<Position>(step(pose->at, *d)) : std::nullopt);
    });
    if (spec.from_outside) {
      queue_.schedule_at(at, [this, v, k, spec] {
        started(k);
        v->arrive_outside(spec.start);
      });
    } else {
      queue_.schedule_at(at, [this, v, k, spec] {
        started(k);
        v->place(spec.start);
      });
    }
  }
}

// Each lifelong vehicle draws from a stream of its own, in the order it reaches its
// goals, so a seed gives the same goals whatever the others do (and the same for
// another traffic rule): uniform over the cells it can reach and come back from,
// other than the one it stands on.
GuidedVehicle::NextGoal TrafficRun::next_goal_for(std::size_t vehicle) {
  const GridMap& map = scenario_.map;
  if (goal_pool_of_.empty()) goal_pool_of_.resize(map.slot_count());
  const Position start = scenario_.vehicles[vehicle].start;
  auto& pool = goal_pool_of_[map.id_of(start).value];
  if (!pool) {
    pool = std::make_shared<const std::vector<CellId>>(mutually_reachable(map, start));
    for (CellId c : *pool) goal_pool_of_[c.value] = pool;
  }
  return [cells = pool, rng = Rng(scenario_.seed, StreamPurpose::Lifelong, vehicle)](
             VehicleId, CellId reached) mutable -> std::optional<CellId> {
    if (cells->size() < 2) return std::nullopt;  // nowhere else to go
    CellId next = reached;
    while (next == reached) next = (*cells)[rng.below(cells->size())];
    return next;
  };
}

// A scripted change of a cell the failure process draws for takes it out of the
// process's hands (removed, or crashed by the script) or gives it back (added, or
// recovered by the script): worlds/failure_process.hpp. So the process never
// recovers a cell the script removed or crashed, and a crash of a cell the process
// had failed leaves it crashed, now the script's to recover.
void TrafficRun::apply(const ScriptedEvent& e) {
  switch (e.kind) {
    case ScriptedEvent::Kind::Add:
      network_.add_cell(e.cell);
      if (failures_) failures_->take_back(e.cell);
      break;
    case ScriptedEvent::Kind::Remove:
      if (failures_) failures_->release(e.cell);
      network_.remove_cell(e.cell);
      break;
    case ScriptedEvent::Kind::Crash:
      if (!failures_ || !failures_->release(e.cell)) network_.crash_cell(e.cell);
      break;
    case ScriptedEvent::Kind::Recover:
      network_.recover_cell(e.cell);
      if (failures_) failures_->take_back(e.cell);
      break;
  }
}

void TrafficRun::run(const std::function<void(double, double)>& progress) {
  warm_up();
  world_->begin_scenario();
  start_vehicles();
  const SimTime t0 = queue_.now();
  for (const ScriptedEvent& e : scenario_.events) {
    queue_.schedule_at(t0 + from_seconds(e.t_s), [this, e] { apply(e); });
  }
  if (scenario_.dynamics) {
    const GridMap& map = scenario_.map;
    failures_ = std::make_unique<FailureProcess>(
        queue_, scenario_.may_fail, *scenario_.dynamics,
        [this, &map](Position p) { return network_.floor_covered(map.id_of(p)); },
        [this](Position p, bool failed) {
          if (failed) {
            network_.crash_cell(p);
          } else {
            network_.recover_cell(p);
          }
        });
    failures_->start();
  }
  const SimTime end = t0 + from_seconds(scenario_.duration_s);
  const SimDuration slice = from_seconds(1.0);
  double next_progress = 0.0;
  while (queue_.now() < end) {
    world_->run_until(queue_, std::min(end, queue_.now() + slice));
    note_finished();
    if (all_done() && !scenario_.vehicles.empty()) break;  // the cells alone run their whole time
    if (progress && scenario_time() >= next_progress) {
      progress(scenario_time(), scenario_.duration_s);
      next_progress += 10.0;
    }
  }
}

// From now on the guided vehicle `k` can be idle or busy (in index order, as before).
void TrafficRun::started(std::uint32_t k) {
  unfinished_.insert(std::upper_bound(unfinished_.begin(), unfinished_.end(), k), k);
  --not_started_;
}

// Vehicles that reached their last destination have no work left (for stalls).
// Those not yet started and those that left the system cannot change: not looked at.
void TrafficRun::note_finished() {
  std::size_t keep = 0;
  for (const std::uint32_t k : unfinished_) {
    const GuidedVehicle& v = *guided_[k];
    const std::uint32_t i = v.id().value;
    const bool idle = v.done() || v.dwelling(queue_.now());  // finished, or dwelling
    if (idle != finished_noted_[i]) {                        // finished, or (making way, dwell over) busy again
      finished_noted_[i] = idle;
      deadlock_.set_work_left(v.id(), !idle);
      if (idle) deadlock_.set_wanted(v.id(), std::nullopt);
    }
    if (v.phase() != GuidedVehicle::Phase::Left) unfinished_[keep++] = k;  // left the system: done for good
  }
  unfinished_.resize(keep);
  for (std::size_t i = 0; i < self_nav_.size(); ++i) {
    if (self_nav_[i]->done() && !finished_noted_[i]) {
      finished_noted_[i] = true;
      deadlock_.set_work_left(VehicleId{static_cast<std::uint32_t>(i)}, false);
    }
  }
}

bool TrafficRun::all_done() const {
  return not_started_ == 0 &&
         std::all_of(unfinished_.begin(), unfinished_.end(), [this](std::uint32_t k) { return guided_[k]->done(); }) &&
         std::all_of(self_nav_.begin(), self_nav_.end(), [](const auto& v) { return v->done(); }) &&
         guided_.size() + self_nav_.size() == scenario_.vehicles.size();
}

double TrafficRun::end_s() const { return scenario_time(); }

std::vector<MoveRecord> TrafficRun::unfinished_moves() const {
  std::vector<MoveRecord> out;
  for (std::uint32_t v = 0; v < moving_.size(); ++v) {
    if (moving_[v]) out.push_back({VehicleId{v}, departed_at_[v], 0.0, moving_[v]->first, moving_[v]->second, true});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const MoveRecord& a, const MoveRecord& b) { return a.t_depart_s < b.t_depart_s; });
  return out;
}

std::vector<VehicleOutcome> TrafficRun::outcomes() const {
  std::vector<VehicleOutcome> out;
  auto rel = [this](std::optional<SimTime> t) {
    return t ? std::optional<double>(to_seconds(*t) - warmup_s_) : std::nullopt;
  };
  for (std::size_t i = 0; i < scenario_.vehicles.size(); ++i) {
    VehicleOutcome o;
    o.name = scenario_.vehicles[i].name;
    if (i < guided_.size()) {
      const GuidedVehicle& v = *guided_[i];
      o.steps = v.steps();
      o.done = v.done();
      o.entered_s = rel(v.entered_at());
      o.done_s = rel(v.done_at());
      o.destinations_left = v.destinations_left();
      o.protocol = v.stats();
      o.goals = v.goals_reached();
      if (v.bay()) o.bay = scenario_.map.position_of(*v.bay());
      o.parked_s = rel(v.parked_at());
      o.unparked_s = rel(v.unparked_at());
      const double stall_s = DeadlockParams{}.stall_s;
      o.no_progress = !v.done() && !v.dwelling(queue_.now()) && v.progress_at() &&
                      to_seconds(queue_.now() - *v.progress_at()) >= stall_s;
    } else if (i < self_nav_.size()) {
      const SelfNavVehicle& v = *self_nav_[i];
      o.steps = v.steps();
      o.done = v.done();
      if (v.done_at_s()) o.done_s = *v.done_at_s() - warmup_s_;
      o.entered_s = scenario_.vehicles[i].enter_s;
      o.destinations_left = v.destinations_left();
    }
    out.push_back(o);
  }
  return out;
}

void TrafficRun::on_enter(VehicleId v, Position at) {
  const double t = scenario_time();
  moves_.push_back({v, t, t, std::nullopt, at});
}

void TrafficRun::on_depart(VehicleId v, Position from, Position to) {
  departed_at_[v.value] = scenario_time();
  moving_[v.value] = {from, to};
}

void TrafficRun::on_arrive(VehicleId v, Position from, Position at) {
  moves_.push_back({v, departed_at_[v.value], scenario_time(), from, at});
  moving_[v.value].reset();
  if (v.value < guided_.size()) guided_[v.value]->arrived();
  if (v.value < self_nav_.size()) self_nav_[v.value]->on_arrive(v, from, at);
}

void TrafficRun::on_leave(VehicleId v, Position at) {
  const double t = scenario_time();
  moves_.push_back({v, t, t, at, std::nullopt});
}

}  // namespace afada
