#include "sim/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>

#include "core/input_error.hpp"
#include "core/movingai_scen.hpp"
#include "core/rng.hpp"
#include "core/topology.hpp"
#include "sim/scenario_reader.hpp"

namespace afada {

std::string_view controller_name(Controller c) { return c == Controller::Afada ? "afada" : "self_nav"; }

std::string_view backend_name(Backend b) { return b == Backend::Grid ? "grid" : "sumo"; }

Backend parse_backend(std::string_view name, const std::string& source, int line) {
  for (const Backend b : {Backend::Grid, Backend::Sumo}) {
    if (name == backend_name(b)) return b;
  }
  throw InputError(source, line, fmt::format("backend: expected grid or sumo, not '{}'", name));
}

namespace {

void read_channel(const YamlReader& r, const YAML::Node& n, const char* where, ChannelParams& c) {
  r.check_keys(n, where, {"latency_s", "jitter_s", "loss", "duplication"});
  r.number_into(n, "latency_s", c.latency_s, 0.0, 60.0);
  r.number_into(n, "jitter_s", c.latency_jitter_s, 0.0, 60.0);
  r.number_into(n, "loss", c.loss, 0.0, 0.99);
  r.number_into(n, "duplication", c.duplication, 0.0, 1.0);
}

void read_protocol(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  r.check_keys(n, "protocol",
               {"reservation", "horizon", "random_choice", "tie_break", "push", "use_window_s", "hop_s", "margin_s",
                "reply_timeout_s", "release_fallback_s", "inherit_s", "book_bays", "booking_lease_s", "bay_release_wait_s",
                "ask_timeout_s", "retry_wait_s", "drive_through"});
  ReservationParams& rp = s.network.reservation;
  int horizon = rp.horizon;
  if (const YAML::Node m = n["reservation"]) horizon = r.choice<int>(m, "reservation", {{"single", 1}, {"multi", 4}});
  if (const YAML::Node h = n["horizon"]) {
    if (horizon == 1 && n["reservation"]) r.fail(h, "horizon: only for 'reservation: multi'");
    r.integer_into(n, "horizon", horizon, 2, 64);
  }
  rp.set_horizon(horizon);  // multi-step drives through what it holds, unless told not to (below)
  r.number_into(n, "random_choice", rp.random_choice, 0.0, 1.0);
  if (const YAML::Node t = n["tie_break"]) {
    rp.tie_break = r.choice<ReservationParams::TieBreak>(
        t, "tie_break",
        {{"priority", ReservationParams::TieBreak::Priority},
         {"random", ReservationParams::TieBreak::Random},
         {"inherit", ReservationParams::TieBreak::Inherit}});
  }
  if (const YAML::Node p = n["push"]) rp.push = r.boolean(p, "push");
  if (const YAML::Node d = n["drive_through"]) {
    rp.drive_through = r.boolean(d, "drive_through");
    s.drive_through_line = d.Mark().line + 1;
    if (rp.drive_through && rp.horizon == 1) r.fail(d, "drive_through: only with multi-step reservation ('reservation: multi' or a horizon above 1; a grant of one cell has nothing to drive through)");
  }
  // Booking goes with the inheritance rule unless the scenario says otherwise.
  rp.book_bays = rp.tie_break == ReservationParams::TieBreak::Inherit;
  if (const YAML::Node b = n["book_bays"]) rp.book_bays = r.boolean(b, "book_bays");
  r.number_into(n, "booking_lease_s", rp.booking_lease_s, 1.0, 1e6);
  r.number_into(n, "bay_release_wait_s", rp.bay_release_wait_s, 0.0, 1e6);
  r.number_into(n, "use_window_s", rp.timing.use_window_s, 0.01, 600.0);
  r.number_into(n, "hop_s", rp.timing.hop_s, 0.0, 600.0);
  r.number_into(n, "margin_s", rp.timing.margin_s, 0.0, 600.0);
  r.number_into(n, "reply_timeout_s", rp.reply_timeout_s, 0.001, 600.0);
  r.number_into(n, "release_fallback_s", rp.release_fallback_s, 0.0, 600.0);
  r.number_into(n, "inherit_s", rp.inherit_s, 0.01, 600.0);
  r.number_into(n, "ask_timeout_s", s.vehicle.ask_timeout_s, 0.001, 600.0);
  r.number_into(n, "retry_wait_s", s.vehicle.retry_wait_s, 0.001, 600.0);
}

void read_routing(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  r.check_keys(n, "routing",
               {"period_s", "heartbeat_s", "timeout_s", "suspect_after_s", "max_diameter", "recovery", "destinations"});
  CellNetworkParams& p = s.network;
  r.number_into(n, "period_s", p.routing_period_s, 0.001, 3600.0);
  r.number_into(n, "heartbeat_s", p.heartbeat_period_s, 0.001, 3600.0);
  r.number_into(n, "timeout_s", p.heartbeat_timeout_s, 0.001, 3600.0);
  r.number_into(n, "suspect_after_s", p.suspect_after_s, 0.0, 3600.0);
  r.integer_into(n, "max_diameter", p.max_diameter, 0, kMaxDiameterLimit);
  if (const YAML::Node m = n["recovery"]) {
    p.recovery = r.choice<RecoveryState>(
        m, "recovery",
        {{"keep", RecoveryState::Keep}, {"empty", RecoveryState::Empty}, {"corrupt", RecoveryState::Corrupt}});
  }
  // A neighbour silent for less than a heartbeat period would be dropped between
  // two heartbeats, and the warm-up would never converge.
  if (const auto problem = detection_timing_problem(p)) {
    const bool suspicion = problem->rfind("suspect", 0) == 0;
    r.fail(suspicion ? n["suspect_after_s"] : (n["timeout_s"] ? n["timeout_s"] : n["heartbeat_s"]),
           "routing: " + *problem);
  }
  if (const YAML::Node d = n["destinations"]) {
    s.route_used_destinations = r.choice<bool>(d, "destinations", {{"all", false}, {"used", true}});
  }
  // The cells guide a vehicle only to cells fewer than D moves away. With
  // `destinations: used`, checked once the vehicles are known (check_destinations).
  if (p.max_diameter != 0 && !s.route_used_destinations) {
    const int diameter = Topology(s.map).diameter();
    if (p.max_diameter <= diameter) {
      r.fail(n["max_diameter"],
             fmt::format("routing: max_diameter {} must exceed the map's diameter {} (the cells route only to cells "
                         "fewer than D moves away; 0 is the default, {})",
                         p.max_diameter, diameter, default_max_diameter(diameter)));
    }
  }
}

void read_dynamics(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  r.check_keys(n, "dynamics", {"p", "q", "period_s", "cells"});
  FailureParams f;
  r.number_into(n, "p", f.p, 0.0, 1.0);
  r.number_into(n, "q", f.q, 0.0, 1.0);
  r.number_into(n, "period_s", f.period_s, 0.001, 3600.0);
  s.may_fail.clear();
  const YAML::Node cells = n["cells"];
  if (!cells || (cells.IsScalar() && cells.as<std::string>() == "map")) {
    for (std::uint32_t v = 0; v < s.map.slot_count(); ++v) {
      const Position p = s.map.position_of(CellId{v});
      if (s.map.has_cell(p) && s.map.at(p).may_fail) s.may_fail.push_back(p);
    }
  } else if (cells.IsScalar() && cells.as<std::string>() == "all") {
    for (std::uint32_t v = 0; v < s.map.slot_count(); ++v) {
      const Position p = s.map.position_of(CellId{v});
      if (s.map.has_cell(p)) s.may_fail.push_back(p);
    }
  } else if (cells.IsSequence()) {
    std::set<Position> seen;
    for (const YAML::Node& c : cells) {
      const Position p = r.cell(c, "dynamics.cells", s.map);
      if (!s.map.has_cell(p)) r.fail(c, fmt::format("dynamics.cells: {} is not a cell of the map", to_string(p)));
      if (!seen.insert(p).second) r.fail(c, fmt::format("dynamics.cells: {} is listed twice", to_string(p)));
      s.may_fail.push_back(p);
    }
  } else {
    r.fail(cells, "dynamics.cells: expected 'map' (the map's may-fail cells), 'all', or a list of [x, y]");
  }
  s.dynamics = f;
}

void read_events(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  if (!n.IsSequence()) r.fail(n, "events: expected a list of {t_s: T, add|remove|crash|recover: [x, y]}");
  const std::map<std::string, ScriptedEvent::Kind> kinds{{"add", ScriptedEvent::Kind::Add},
                                                         {"remove", ScriptedEvent::Kind::Remove},
                                                         {"crash", ScriptedEvent::Kind::Crash},
                                                         {"recover", ScriptedEvent::Kind::Recover}};
  for (const YAML::Node& e : n) {
    r.check_keys(e, "events", {"t_s", "add", "remove", "crash", "recover"});
    if (!e["t_s"]) r.fail(e, "events: each event needs t_s");
    ScriptedEvent ev;
    ev.t_s = r.number(e["t_s"], "t_s", 0.0, 1e9);
    ev.line = e.Mark().line + 1;
    int actions = 0;
    for (const auto& [key, kind] : kinds) {
      if (const YAML::Node c = e[key]) {
        ev.kind = kind;
        ev.cell = r.cell(c, key.c_str(), s.map);
        ++actions;
      }
    }
    if (actions != 1) r.fail(e, "events: each event needs exactly one of add, remove, crash, recover");
    s.events.push_back(ev);
  }
}

void read_vehicles(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  if (!n.IsSequence()) r.fail(n, "vehicles: expected a list of vehicles");
  for (const YAML::Node& v : n) {
    r.check_keys(
        v, "vehicles",
        {"name", "start", "destinations", "order", "enter_s", "outside", "leave", "dwell_s", "park", "lifelong"});
    VehicleSpec spec;
    spec.line = v.Mark().line + 1;
    spec.name = v["name"] ? r.text(v["name"], "name") : fmt::format("v{}", s.vehicles.size());
    if (spec.name.empty() || spec.name.find_first_of(",\"\n\r") != std::string::npos) {
      r.fail(v["name"], "name: expected a non-empty name without commas, quotes or line breaks (it is a CSV field)");
    }
    if (!v["start"]) r.fail(v, "vehicles: each vehicle needs a start");
    spec.start = r.cell(v["start"], "start", s.map);
    const YAML::Node d = v["destinations"];
    if (!d || !d.IsSequence() || d.size() == 0) r.fail(v, "vehicles: each vehicle needs a list of destinations");
    for (const YAML::Node& c : d) spec.destinations.push_back(r.cell(c, "destinations", s.map));
    if (const YAML::Node o = v["order"]) {
      const int order = r.choice<int>(o, "order", {{"ordered", 0}, {"any", 1}, {"one", 2}});
      spec.any_order = order == 1;
      spec.any_one = order == 2;
    }
    if (const YAML::Node k = v["park"]) {
      spec.park = r.choice<BaySearch>(
          k, "park", {{"none", BaySearch::None}, {"greedy", BaySearch::Greedy}, {"gradient", BaySearch::Gradient}});
    }
    r.number_into(v, "enter_s", spec.enter_s, 0.0, 1e9);
    r.number_into(v, "dwell_s", spec.dwell_s, 0.0, 1e9);
    if (const YAML::Node o = v["outside"]) spec.from_outside = r.boolean(o, "outside");
    if (const YAML::Node l = v["leave"]) spec.leave_at_end = r.boolean(l, "leave");
    if (const YAML::Node l = v["lifelong"]) spec.lifelong = r.boolean(l, "lifelong");
    if (spec.enter_s > 0.0) spec.from_outside = true;  // a vehicle that comes later must be let in
    s.vehicles.push_back(spec);
  }
}

void read_scen(const YamlReader& r, const YAML::Node& n, Scenario& s, const std::filesystem::path& base) {
  r.check_keys(n, "scen", {"file", "agents", "lifelong"});
  if (!n["file"] || !n["agents"]) r.fail(n, "scen: needs file and agents");
  const std::filesystem::path file = base / r.text(n["file"], "file");
  // 0 agents: the cells alone for duration_s, what routing costs a run by itself.
  std::size_t agents = 0;
  r.integer_into(n, "agents", agents, 0, 100000);
  const bool lifelong = n["lifelong"] && r.boolean(n["lifelong"], "lifelong");
  const MovingAiScen scen = MovingAiScen::read(file);
  std::size_t task = 0;
  for (const ScenTask& t : scen.first(agents, s.map)) {
    VehicleSpec v;
    v.name = fmt::format("a{}", task++);  // agent i of the instance takes task i
    v.start = t.start;
    v.destinations = {t.goal};
    v.lifelong = lifelong;
    v.line = n.Mark().line + 1;
    s.vehicles.push_back(v);
  }
  s.scen_file = file.string();
}

// `destinations: used`: the memory the restricted tables take, and D against the
// longest route to a destination (where `all` compares it with the map's diameter,
// a BFS from every cell), once the vehicles are read.
void check_destinations(const YamlReader& r, const YAML::Node& root, Scenario& s, const MemoryLimit& limit) {
  const YAML::Node d = root["routing"]["destinations"];
  // A lifelong vehicle's goals are drawn during the run, anywhere on the floor.
  for (const VehicleSpec& v : s.vehicles) {
    if (v.lifelong) {
      r.fail(d, fmt::format("routing: destinations: used does not go with lifelong vehicles ({} draws its goals "
                            "during the run, anywhere: they need `all`)",
                            v.name));
    }
  }
  std::vector<CellId> keys = scenario_destinations(s);
  check_routing_memory(s.map, limit, s.source, d.Mark().line + 1, "routing: destinations: used: ", keys.size());
  const std::uint16_t max_diameter = s.network.max_diameter;
  if (max_diameter != 0) {
    const int longest = Topology(s.map).longest_route_to(keys);
    if (max_diameter <= longest) {
      r.fail(root["routing"]["max_diameter"],
             fmt::format("routing: max_diameter {} must exceed the longest route to a destination, {} (the cells "
                         "route only to cells fewer than D moves away; 0 is the default, {})",
                         max_diameter, longest, default_max_diameter(longest)));
    }
  }
  s.network.destinations = std::move(keys);
}

}  // namespace

std::vector<CellId> scenario_destinations(const Scenario& s) {
  std::vector<bool> key(s.map.slot_count(), false);
  bool parks = false;
  for (const VehicleSpec& v : s.vehicles) {
    for (const Position& d : v.destinations) key[s.map.id_of(d).value] = true;
    parks |= v.park != BaySearch::None;
  }
  for (std::uint32_t id = 0; id < s.map.slot_count() && parks; ++id) {
    const Position p = s.map.position_of(CellId{id});
    if (s.map.has_cell(p) && s.map.at(p).kind == CellKind::Bay) key[id] = true;
  }
  std::vector<CellId> keys;
  for (std::uint32_t id = 0; id < s.map.slot_count(); ++id) {
    if (key[id]) keys.push_back(CellId{id});
  }
  return keys;
}

namespace {

// Where the second document of `text` starts: the line of its "---", the last one
// before its first node (an empty document has no node: the last one of all).
int second_document_line(const std::string& text, const YAML::Node& second) {
  const int node_line = second.Mark().line >= 0 && !second.IsNull() ? second.Mark().line + 1 : INT_MAX;
  int line = 0, at = 1;
  for (std::size_t start = 0; start < text.size() && at <= node_line; ++at) {
    if (text.compare(start, 3, "---") == 0) line = at;
    start = std::min(text.find('\n', start), text.size()) + 1;
  }
  if (line > 0) return line;
  return node_line == INT_MAX ? 0 : node_line;
}

// The one YAML document of `text`: a second (after ---) would be ignored silently.
YAML::Node load_document(const std::string& text, const std::string& source) {
  try {
    const std::vector<YAML::Node> documents = YAML::LoadAll(text);
    if (documents.size() > 1) {
      throw InputError(source, second_document_line(text, documents[1]),
                       "a second YAML document (after ---): a scenario is one document");
    }
    if (!documents.empty()) return documents.front();
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, fmt::format("not valid YAML: {}", e.msg));
  }
  return YAML::Node();
}

// The scenario's own scalars: name, sizes, seed, backend, controller and times.
void read_top_level(const YamlReader& r, const YAML::Node& root, Scenario& s) {
  s.name = root["name"] ? r.text(root["name"], "name") : std::filesystem::path(s.source).stem().string();
  r.number_into(root, "cell_size_m", s.cell_size_m, 0.01, 1000.0);
  r.number_into(root, "sumo_step_s", s.sumo_step_s, 0.01, 1.0);
  if (!whole_milliseconds(s.sumo_step_s)) {
    r.fail(root["sumo_step_s"], "sumo_step_s: expected whole milliseconds (SUMO's clock), e.g. 0.1 or 0.25");
  }
  if (const YAML::Node n = root["seed"]) {
    const std::optional<std::uint64_t> seed = n.IsScalar() ? parse_seed(n.Scalar()) : std::nullopt;
    if (!seed) r.fail(n, "seed: expected " + seed_expectation());
    s.seed = *seed;
  }
  if (const YAML::Node b = root["backend"]) {
    s.backend = r.choice<Backend>(b, "backend", {{"grid", Backend::Grid}, {"sumo", Backend::Sumo}});
    s.backend_given = true;
  }
  if (const YAML::Node c = root["controller"]) {
    s.controller =
        r.choice<Controller>(c, "controller", {{"afada", Controller::Afada}, {"self_nav", Controller::SelfNav}});
  }
  r.number_into(root, "duration_s", s.duration_s, 0.001, 1e9);
  if (const YAML::Node w = root["warmup_s"]) {
    if (w.IsScalar() && w.as<std::string>() == "converged") {
      s.warmup_s.reset();
    } else {
      s.warmup_s = r.number(w, "warmup_s", 0.0, 1e9);
    }
  }
}

// `world:` the grid backend's move times, and those of single cells.
void read_world(const YamlReader& r, const YAML::Node& n, Scenario& s) {
  r.check_keys(n, "world", {"move_time_s", "jitter_s", "cells"});
  r.number_into(n, "move_time_s", s.world.move_duration_s, 0.001, 3600.0);
  r.number_into(n, "jitter_s", s.world.move_jitter_s, 0.0, 3600.0);
  if (const YAML::Node cells = n["cells"]) {
    if (!cells.IsSequence()) r.fail(cells, "world.cells: expected a list of {cell: [x, y], move_time_s: T}");
    for (const YAML::Node& c : cells) {
      r.check_keys(c, "world.cells", {"cell", "move_time_s"});
      if (!c["cell"] || !c["move_time_s"]) r.fail(c, "world.cells: each entry needs cell and move_time_s");
      const Position p = r.cell(c["cell"], "world.cells", s.map);
      if (!s.cell_move_time_s.emplace(p, r.number(c["move_time_s"], "move_time_s", 0.001, 3600.0)).second) {
        r.fail(c, fmt::format("world.cells: {} is listed twice", to_string(p)));
      }
    }
  }
}

}  // namespace

bool whole_milliseconds(double seconds) { return std::abs(seconds * 1000.0 - std::round(seconds * 1000.0)) < 1e-6; }

Scenario parse_scenario(const std::string& text, const std::string& source, const std::filesystem::path& base_dir,
                        const MemoryLimit& limit) {
  const YamlReader r(source);
  const YAML::Node root = load_document(text, source);
  r.check_keys(
      root, "scenario",
      {"name", "map", "cell_size_m", "sumo_step_s", "seed", "backend", "controller", "duration_s", "warmup_s",
       "protocol", "routing", "channel", "vehicle_link", "world", "dynamics", "events", "vehicles", "scen", "parking"});
  Scenario s;
  s.source = source;
  if (!root["map"]) throw InputError(source, 1, "scenario: 'map' (the map file) is required");
  s.map_file = base_dir / r.text(root["map"], "map");
  s.map = GridMap::read(s.map_file);
  // Restricted tables are judged once their destinations are known (check_destinations).
  const YAML::Node used = root["routing"] && root["routing"].IsMap() ? root["routing"]["destinations"] : YAML::Node();
  if (!used || !used.IsScalar() || used.as<std::string>() != "used") {
    check_routing_memory(s.map, limit, source, root["map"].Mark().line + 1, "map: ");
  }
  read_top_level(r, root, s);
  if (const YAML::Node n = root["protocol"]) read_protocol(r, n, s);
  if (const YAML::Node n = root["routing"]) read_routing(r, n, s);
  if (const YAML::Node n = root["channel"]) read_channel(r, n, "channel", s.network.channel);
  if (const YAML::Node n = root["vehicle_link"]) read_channel(r, n, "vehicle_link", s.network.vehicle_link);
  if (const YAML::Node n = root["world"]) read_world(r, n, s);
  if (const YAML::Node n = root["dynamics"]) read_dynamics(r, n, s);
  if (const YAML::Node n = root["events"]) read_events(r, n, s);
  if (const YAML::Node n = root["vehicles"]) read_vehicles(r, n, s);
  if (const YAML::Node n = root["scen"]) read_scen(r, n, s, base_dir);
  if (const YAML::Node n = root["parking"]) read_parking(r, n, s, base_dir);
  if (s.vehicles.empty() && !root["scen"]) {
    throw InputError(source, 1, "scenario: no vehicles (give 'vehicles', 'scen' or a 'parking' demand)");
  }
  s.events = validate_events(s.map, std::move(s.events), source);
  finalize_scenario(s);
  if (s.route_used_destinations) check_destinations(r, root, s, limit);
  return s;
}

Scenario read_scenario(const std::filesystem::path& file, const MemoryLimit& limit) {
  return parse_scenario(read_input_file(file, "scenario"), file.string(), file.parent_path(), limit);
}

}  // namespace afada
