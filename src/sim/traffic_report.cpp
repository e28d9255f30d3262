#include "sim/traffic_report.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "sim/routing_report.hpp"

namespace afada {

namespace {

using nlohmann::ordered_json;

ordered_json channel_json(const ChannelParams& c) {
  return {
      {"latency_s", c.latency_s}, {"jitter_s", c.latency_jitter_s}, {"loss", c.loss}, {"duplication", c.duplication}};
}

ordered_json optional_json(const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); }

ordered_json position_json(Position p) { return ordered_json::array({p.x, p.y}); }

// What the report and the summary both say about the vehicles.
struct Totals {
  std::size_t done = 0;
  std::uint64_t steps = 0;
  double makespan_s = 0.0;  // the last completion of a vehicle that is done
  std::size_t no_progress = 0;
};

Totals totals_of(const std::vector<VehicleOutcome>& outcomes) {
  Totals t;
  for (const VehicleOutcome& o : outcomes) {
    t.steps += o.steps;
    t.no_progress += o.no_progress ? 1 : 0;
    if (o.done) {
      ++t.done;
      t.makespan_s = std::max(t.makespan_s, o.done_s.value_or(0.0));
    }
  }
  return t;
}

ordered_json protocol_json(const Scenario& s) {
  const ReservationParams& r = s.network.reservation;
  return {{"reservation", r.horizon == 1 ? "single" : "multi"},
          {"horizon", r.horizon},
          {"random_choice", r.random_choice},
          {"tie_break", tie_break_name(r.tie_break)},
          {"push", r.push},
          {"drive_through", r.drive_through},
          {"use_window_s", r.timing.use_window_s},
          {"move_time_max_s", r.timing.move_time_max_s},
          {"hop_s", r.timing.hop_s},
          {"margin_s", r.timing.margin_s},
          {"reply_timeout_s", r.reply_timeout_s},
          {"release_fallback_s", r.release_fallback_s},
          {"inherit_s", r.inherit_s},
          {"book_bays", r.book_bays},
          {"booking_lease_s", r.booking_lease_s},
          {"bay_release_wait_s", r.bay_release_wait_s},
          {"ask_timeout_s", s.vehicle.ask_timeout_s},
          {"retry_wait_s", s.vehicle.retry_wait_s}};
}

ordered_json parking_json(const Scenario::Parking& lot) {
  const parking::DemandDef& d = lot.demand;
  return {{"search", lot.search == BaySearch::Greedy ? "greedy" : "gradient"},
          {"routes", lot.routes.empty() ? ordered_json(nullptr) : ordered_json(lot.routes)},
          {"rate_per_h", d.rate_per_h},
          {"duration_s", d.duration_s},
          {"dwell", parking::dwell_text(d.dwell)},
          {"entry_choice", parking::to_string(d.entry_choice)},
          {"exit_choice", lot.any_exit ? std::string("any") : parking::to_string(d.exit_choice)},
          {"seed", d.seed}};
}

ordered_json parameters_json(const TrafficRun& run) {
  const Scenario& s = run.scenario();
  const CellNetworkParams& n = s.network;
  ordered_json p;
  p["backend"] = backend_name(s.backend);
  p["controller"] = controller_name(s.controller);
  p["cell_size_m"] = s.cell_size_m;
  p["sumo_step_s"] = s.sumo_step_s;
  p["duration_s"] = s.duration_s;
  p["warmup"] = s.warmup_s ? ordered_json(*s.warmup_s) : ordered_json("converged");
  p["protocol"] = protocol_json(s);
  p["routing"] = {{"period_s", n.routing_period_s},
                  {"heartbeat_s", n.heartbeat_period_s},
                  {"timeout_s", n.heartbeat_timeout_s},
                  {"max_diameter", run.network().max_diameter()},
                  {"recovery", recovery_name(n.recovery)}};
  // Only when restricted, so that the metrics of every other scenario stay as they were.
  if (s.route_used_destinations) {
    p["routing"]["destinations"] = "used";
    p["routing"]["destination_count"] = run.network().route_keys().size();
  }
  p["channel"] = channel_json(n.channel);
  p["vehicle_link"] = channel_json(n.vehicle_link);
  ordered_json slow = ordered_json::array();
  for (const auto& [cell, t] : s.cell_move_time_s) slow.push_back({{"cell", position_json(cell)}, {"move_time_s", t}});
  p["world"] = {{"move_time_s", s.world.move_duration_s}, {"jitter_s", s.world.move_jitter_s}, {"cells", slow}};
  if (s.dynamics) {
    ordered_json cells = ordered_json::array();
    for (Position c : s.may_fail) cells.push_back(position_json(c));
    p["dynamics"] = {{"p", s.dynamics->p}, {"q", s.dynamics->q}, {"period_s", s.dynamics->period_s}, {"cells", cells}};
  } else {
    p["dynamics"] = nullptr;
  }
  ordered_json events = ordered_json::array();
  for (const ScriptedEvent& e : s.events) {
    events.push_back({{"t_s", e.t_s}, {"kind", kind_name(e.kind)}, {"cell", position_json(e.cell)}});
  }
  p["events"] = events;
  if (s.parking) p["parking"] = parking_json(*s.parking);
  return p;
}

// Messages of the reservation protocol, the vehicle link and bay booking: what
// vehicles cost (routing and heartbeats run whether they move or not).
std::uint64_t protocol_messages(const CellNetwork& net) {
  std::uint64_t n = 0;
  for (std::size_t k = 0; k < kMessageKindCount; ++k) {
    const auto kind = static_cast<MessageKind>(k);
    if (kind != MessageKind::Heartbeat && kind != MessageKind::RoutingTable) n += net.counts(kind).sent;
  }
  return n;
}

// The League of Robot Runners' figures of a lifelong run: goals reached in the
// scenario's time (the run's end, after the warm-up), per second and per agent,
// and per move time, the nearest thing the grid has to a synchronous step.
ordered_json lifelong_json(const TrafficRun& run, const std::vector<VehicleOutcome>& outcomes, std::size_t agents) {
  std::uint64_t goals = 0, moves = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (run.scenario().vehicles[i].lifelong) goals += outcomes[i].goals;
    moves += outcomes[i].steps;
  }
  const double t = run.end_s();
  const double per_s = t > 0.0 ? static_cast<double>(goals) / t : 0.0;
  const std::uint64_t msgs = protocol_messages(run.network());
  return {
      {"agents", agents},
      {"duration_s", t},
      {"goals_reached", goals},
      {"goals_per_s", per_s},
      {"goals_per_s_per_agent", agents > 0 ? ordered_json(per_s / static_cast<double>(agents)) : ordered_json(nullptr)},
      {"move_time_s", run.scenario().world.move_duration_s},
      {"goals_per_move_time", per_s * run.scenario().world.move_duration_s},
      {"moves", moves},
      {"protocol_messages", msgs},
      {"messages_per_move",
       moves > 0 ? ordered_json(static_cast<double>(msgs) / static_cast<double>(moves)) : ordered_json(nullptr)}};
}

// The first 100 violations (or faults) tell the story.
ordered_json first_violations(const TrafficRun& run, const std::vector<SafetyViolation>& list) {
  ordered_json out = ordered_json::array();
  for (const SafetyViolation& v : list) {
    if (out.size() >= 100) break;
    out.push_back({{"t_s", v.t_s - run.warmup_s()},
                   {"vehicle", run.scenario().vehicles[v.vehicle.value].name},
                   {"cell", position_json(v.cell)},
                   {"what", v.what}});
  }
  return out;
}

// collisions, illegal_moves (of those: moves the floor does not allow, and moves
// that started into a cell that was failed at that moment), violations, and
// failed_during_move: not violations, but moves onto a cell that failed while the
// vehicle was on its way in (a scripted crash), a fault of the floor rather than of
// the protocol.
void add_safety(ordered_json& j, const TrafficRun& run) {
  const SafetyMonitor& safety = run.safety();
  j["collisions"] = safety.collisions();
  j["illegal_moves"] = safety.illegal_moves();
  j["illegal_moves_by_kind"] = {{"not_allowed", safety.count(SafetyViolation::Kind::IllegalMove)},
                                {"into_failed_cell", safety.count(SafetyViolation::Kind::IntoFailedCell)}};
  j["violations"] = first_violations(run, safety.violations());
  j["failed_during_move"] = {{"moves", safety.failed_during_move()}, {"first", first_violations(run, safety.faults())}};
}

ordered_json deadlocks_json(const TrafficRun& run) {
  const DeadlockSummary dls = run.deadlocks().summary();
  ordered_json knots = ordered_json::array();
  for (const DeadlockRecord& d : dls.knots) {
    ordered_json names = ordered_json::array();
    for (VehicleId v : d.vehicles) names.push_back(run.scenario().vehicles[v.value].name);
    knots.push_back({{"vehicles", names},
                     {"caught", d.caught},
                     {"start_s", d.start_s - run.warmup_s()},
                     {"end_s", d.end_s ? ordered_json(*d.end_s - run.warmup_s()) : ordered_json(nullptr)}});
  }
  return {{"detected", dls.knots.size()},
          {"open_at_end", dls.open},
          {"total_s", dls.total_s},
          {"min_duration_s", DeadlockParams{}.min_duration_s},
          {"knots", knots}};
}

ordered_json stalled_json(const TrafficRun& run) {
  const StallSummary st = run.deadlocks().stalls();
  return {{"vehicles", st.vehicles},
          {"episodes", st.episodes},
          {"longest_s", st.longest_s},
          {"threshold_s", DeadlockParams{}.stall_s}};
}

ordered_json vehicle_json(const VehicleOutcome& o, const VehicleSpec& spec) {
  ordered_json v{{"name", o.name},
                 {"steps", o.steps},
                 {"done", o.done},
                 {"entered_s", optional_json(o.entered_s)},
                 {"completion_s", optional_json(o.done_s)},
                 {"destinations_left", o.destinations_left},
                 {"no_progress", o.no_progress}};
  if (o.protocol) {
    v["asks"] = o.protocol->asks;
    v["ask_timeouts"] = o.protocol->ask_timeouts;
    v["waits"] = o.protocol->waits;
    v["stale_answers"] = o.protocol->stale_answers;
    v["missed_deadlines"] = o.protocol->missed_deadlines;
    v["seen_failed"] = o.protocol->seen_failed;
    v["made_way"] = o.protocol->made_way;
    if (o.protocol->gave_up > 0) v["gave_up"] = o.protocol->gave_up;
  }
  if (spec.lifelong) v["goals"] = o.goals;
  if (o.bay) {
    v["bay"] = {o.bay->x, o.bay->y};
    v["parked_s"] = optional_json(o.parked_s);
    v["unparked_s"] = optional_json(o.unparked_s);
  }
  return v;
}

// no_progress, all_done, done, vehicle_count, makespan_s, sum_of_steps, vehicles.
void add_vehicles(ordered_json& j, const TrafficRun& run, const std::vector<VehicleOutcome>& outcomes) {
  const Totals totals = totals_of(outcomes);
  j["no_progress"] = totals.no_progress;
  ordered_json vehicles = ordered_json::array();
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    vehicles.push_back(vehicle_json(outcomes[i], run.scenario().vehicles[i]));
  const bool all_done = totals.done == outcomes.size();
  j["all_done"] = all_done;
  j["done"] = totals.done;
  j["vehicle_count"] = outcomes.size();
  j["makespan_s"] = all_done ? ordered_json(totals.makespan_s) : ordered_json(nullptr);
  j["sum_of_steps"] = totals.steps;
  j["vehicles"] = vehicles;
}

ordered_json messages_json(const CellNetwork& net) {
  ordered_json msgs;
  MessageCounts total;
  for (std::size_t k = 0; k < kMessageKindCount; ++k) {
    const auto kind = static_cast<MessageKind>(k);
    const MessageCounts& c = net.counts(kind);
    msgs[std::string(message_kind_name(kind))] = counts_json(c);
    total += c;
  }
  msgs["total"] = counts_json(total);
  return msgs;
}

ordered_json reservation_json(const ReservationCounters& rc) {
  return {{"requests", rc.requests},
          {"grants", rc.grants},
          {"refusals", rc.refusals},
          {"reply_timeouts", rc.reply_timeouts},
          {"lease_expiries", rc.lease_expiries},
          {"superseded", rc.superseded},
          {"release_fallbacks", rc.release_fallbacks},
          {"quiet_refusals", rc.quiet_refusals},
          {"stale_asks", rc.stale_asks},
          {"inheritances", rc.inheritances},
          {"backtracks", rc.backtracks}};
}

ordered_json failures_json(const FailureProcess& f) {
  std::size_t fails = 0;
  for (const FailureEvent& e : f.history()) fails += e.failed ? 1 : 0;
  return {{"failed", fails}, {"recovered", f.history().size() - fails}};
}

ordered_json wall_clock_json(const TrafficReportInfo& info) {
  ordered_json w = {{"note", "not deterministic; excluded from comparisons"}, {"seconds", info.wall_seconds}};
  if (!info.wall_extra.is_null()) {
    for (const auto& [k, v] : info.wall_extra.items()) w[k] = v;
  }
  return w;
}

}  // namespace

ordered_json traffic_metrics(const TrafficRun& run, const TrafficReportInfo& info) {
  const Scenario& s = run.scenario();
  ordered_json j;
  j["command"] = "run";
  j["scenario"] = {{"file", info.scenario_file}, {"name", s.name}, {"map", s.map_file.string()}};
  if (!s.scen_file.empty()) j["scenario"]["scen"] = s.scen_file;
  j["seed"] = s.seed;
  j["parameters"] = parameters_json(run);
  j["warmup_s"] = run.warmup_s();
  j["warmup_converged"] = run.warmup_converged();
  j["end_s"] = run.end_s();
  add_safety(j, run);
  j["deadlocks"] = deadlocks_json(run);
  j["stalled"] = stalled_json(run);
  const std::vector<VehicleOutcome> outcomes = run.outcomes();
  add_vehicles(j, run, outcomes);
  j["messages"] = messages_json(run.network());
  if (const std::size_t lifelong = static_cast<std::size_t>(
          std::count_if(s.vehicles.begin(), s.vehicles.end(), [](const VehicleSpec& v) { return v.lifelong; }));
      lifelong > 0 || (s.vehicles.empty() && !s.scen_file.empty())) {
    j["lifelong"] = lifelong_json(run, outcomes, lifelong);
  }
  j["reservation"] = reservation_json(run.network().reservation_stats());
  if (const FailureProcess* f = run.failures()) j["failures"] = failures_json(*f);
  if (!info.backend.is_null()) j["backend"] = info.backend;
  j["simulator_events"] = run.events_executed();
  j["wall_clock"] = wall_clock_json(info);
  return j;
}

std::string moves_csv(const TrafficRun& run) {
  fmt::memory_buffer out;  // a big run has hundreds of thousands of moves: written in place
  fmt::format_to(fmt::appender(out), "vehicle,t_depart_s,t_arrive_s,from_x,from_y,to_x,to_y\n");
  const auto& names = run.scenario().vehicles;
  const auto cell = [&out](const std::optional<Position>& p) {
    if (p) {
      fmt::format_to(fmt::appender(out), "{},{}", p->x, p->y);
    } else {
      out.push_back(',');
    }
  };
  const auto row = [&](const MoveRecord& m) {
    if (m.under_way) {
      fmt::format_to(fmt::appender(out), "{},{:.6f},,", names[m.vehicle.value].name, m.t_depart_s);
    } else {
      fmt::format_to(fmt::appender(out), "{},{:.6f},{:.6f},", names[m.vehicle.value].name, m.t_depart_s, m.t_arrive_s);
    }
    cell(m.from);
    out.push_back(',');
    cell(m.to);
    out.push_back('\n');
  };
  for (const MoveRecord& m : run.moves()) row(m);
  // Then the moves under way at the end, without an arrival: a vehicle holds both
  // cells until the end, and the file has a row for each of its steps.
  for (const MoveRecord& m : run.unfinished_moves()) row(m);
  return fmt::to_string(out);
}

std::string traffic_summary(const TrafficRun& run, const TrafficReportInfo& info) {
  const Scenario& s = run.scenario();
  const auto outcomes = run.outcomes();
  const Totals t = totals_of(outcomes);
  const ReservationParams& r = s.network.reservation;
  std::string out = fmt::format("afada run {}: {} on {} ({}x{}), seed {}\n", info.scenario_file, s.name,
                                s.map_file.filename().string(), s.map.width(), s.map.height(), s.seed);
  out +=
      fmt::format("  {} vehicles, controller {}, reservation {} (horizon {}), backend {}\n", outcomes.size(),
                  controller_name(s.controller), r.horizon == 1 ? "single-step" : "multi-step", r.horizon,
                  backend_name(s.backend));
  out += fmt::format("  warm-up {:.1f} s ({}), then {:.1f} s simulated\n", run.warmup_s(),
                     run.warmup_converged() ? "routing converged" : "routing NOT converged", run.end_s());
  out += fmt::format("  done {}/{}{}, sum of steps {}\n", t.done, outcomes.size(),
                     t.done == outcomes.size() ? fmt::format(", makespan {:.1f} s", t.makespan_s) : std::string(),
                     t.steps);
  std::uint64_t goals = 0;
  std::size_t lifelong = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (!s.vehicles[i].lifelong) continue;
    goals += outcomes[i].goals;
    ++lifelong;
  }
  if (lifelong > 0 && run.end_s() > 0.0) {
    const double per_s = static_cast<double>(goals) / run.end_s();
    out += fmt::format("  lifelong: {} goals reached, {:.3f} per second, {:.5f} per second per vehicle\n", goals, per_s,
                       per_s / static_cast<double>(lifelong));
  }
  const DeadlockSummary dls = run.deadlocks().summary();
  out += fmt::format(
      "  collisions {}, illegal moves {}, deadlocks {} ({} open at end), stalled vehicles {}, no_progress {}\n",
      run.safety().collisions(), run.safety().illegal_moves(), dls.knots.size(), dls.open,
      run.deadlocks().stalls().vehicles, t.no_progress);
  if (const std::size_t f = run.safety().failed_during_move(); f > 0) {
    out += fmt::format(
        "  moves onto a cell that failed during the move (a fault of the floor, not counted above): {}\n", f);
  }
  return out;
}

}  // namespace afada
