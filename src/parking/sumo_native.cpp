#include "parking/sumo_native.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "core/rng.hpp"
#include "core/topology.hpp"
#include "parking/native_outputs.hpp"
#include "core/xml_text.hpp"
#include "sumo_files/programs.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada::parking {

namespace {

constexpr std::uint64_t kTargetStream = 0x5041524B00000010ULL;  // "PARK" + 0x10: random first targets
constexpr std::uint64_t kSumoSeedStream = 0x5041524B00000011ULL;
constexpr const char* kType = "car";
const std::set<std::string> kJunctionTypes{"priority", "unregulated", "right_before_left", "allway_stop"};

// The afada network's moves; without `bay_from`, all of them; with it (indexed by
// CellId, the bay's parking cell), a bay only by the edge pair to and from that cell.
Topology moves_of(const GridMap& map, const std::vector<std::optional<Position>>* bay_from = nullptr) {
  if (bay_from == nullptr) return Topology(map);
  return Topology(map, {}, [&map, bay_from](Position a, Position b) {
    const auto& fa = (*bay_from)[map.id_of(a).value];
    const auto& fb = (*bay_from)[map.id_of(b).value];
    return (!fa || *fa == b) && (!fb || *fb == a);
  });
}

// Bay indices by distance from a cell (ties in reading order), at most `k`.
std::vector<int> nearest_bays(const std::vector<std::int32_t>& dist, const NativeLot& lot, const GridMap& map, std::size_t k) {
  std::vector<int> order;
  for (std::size_t i = 0; i < lot.bays.size(); ++i) {
    if (dist[map.id_of(lot.bays[i].cell).value] >= 0) order.push_back(static_cast<int>(i));
  }
  const auto d = [&](int i) { return dist[map.id_of(lot.bays[static_cast<std::size_t>(i)].cell).value]; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d(a) < d(b); });
  if (order.size() > k) order.resize(k);
  return order;
}

}  // namespace

InitialTarget parse_initial_target(const std::string& text, const std::string& source) {
  if (text == "random") return InitialTarget::Random;
  if (text == "nearest") return InitialTarget::Nearest;
  throw InputError(source, 0, fmt::format("'{}': expected random or nearest", text));
}

std::string to_string(InitialTarget t) { return t == InitialTarget::Random ? "random" : "nearest"; }

std::string parking_area_id(Position bay) { return "pa_" + sumo::junction_id(bay); }

void check_native_params(const NativeParams& p) {
  const auto fail = [](const std::string& m) { throw InputError("command line", 0, m); };
  if (kJunctionTypes.count(p.junction_type) == 0) {
    fail(fmt::format("--junctions '{}': expected priority, unregulated, right_before_left or allway_stop",
                     p.junction_type));
  }
  if (p.alternatives < 1) fail("--alternatives: must be >= 1");
  if (!(p.step_s > 0.0 && p.step_s <= 10.0)) fail("--step: must be in (0, 10] seconds");
  if (!(p.drain_s >= 0.0)) fail("--drain: must be >= 0 seconds");
  if (!(p.until_s >= 0.0)) fail("--until: must be >= 0 seconds (0: no fixed horizon)");
  if (!(p.cell_size_m > 0.0)) fail("--cell-size: must be > 0");
  if (!(p.fcd_period_s >= 0.0)) fail("--fcd-every: must be >= 0 seconds (0: no fcd.xml)");
  if (!(p.length_m > 0.0 && p.length_m <= p.cell_size_m)) {
    fail(fmt::format("--length {}: a vehicle must fit one bay of {} m (the lane of one cell)", p.length_m,
                     p.cell_size_m));
  }
  if (!(p.min_gap_m >= 0.0) || !(p.max_speed_mps > 0.0) || !(p.accel > 0.0) || !(p.decel > 0.0)) {
    fail("the vehicle type needs a gap >= 0 and a speed, acceleration and deceleration > 0");
  }
}

namespace {

// Every bay and the cell whose edge into it holds its parkingArea: the first of
// its neighbours in reading order that can enter it.
std::vector<NativeBay> bays_of(const GridMap& map, const Topology& all, const std::string& source) {
  std::vector<NativeBay> bays;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (!map.has_cell({x, y}) || map.at({x, y}).kind != CellKind::Bay) continue;
      const std::vector<CellId> in = all.moves_into(map.id_of({x, y}));
      if (in.empty()) {
        throw InputError(source, 0, fmt::format("bay {} cannot be entered from any cell", to_string(Position{x, y})));
      }
      bays.push_back({{x, y}, map.position_of(in.front())});  // CellId order
    }
  }
  if (bays.empty()) throw InputError(source, 0, "the lot has no bay (grid character P)");
  return bays;
}

// Every bay reachable from every entry and reaching every exit; the bay nearest each entry.
void check_reachable(const GridMap& map, const Topology& g, const std::string& source, NativeLot& lot) {
  for (const auto& [cells, forward, what] : {std::tuple{&lot.ports.entries, true, "reached from entry"},
                                             std::tuple{&lot.ports.exits, false, "left to exit"}}) {
    for (const Position port : *cells) {
      const CellId at = map.id_of(port);
      const std::vector<std::int32_t> d = forward ? g.distances_from(at) : g.distances_to(at);
      for (const NativeBay& b : lot.bays) {
        if (d[map.id_of(b.cell).value] < 0) {
          throw InputError(source, 0, fmt::format("bay {} cannot be {} {}", to_string(b.cell), what, to_string(port)));
        }
      }
      if (forward) lot.nearest_to_entry.push_back(nearest_bays(d, lot, map, 1).front());
    }
  }
}

}  // namespace

NativeLot native_lot(const GridMap& map, const std::string& source, const NativeParams& p) {
  NativeLot lot;
  lot.ports = lot_ports(map, source);
  const Topology all = moves_of(map);
  lot.bays = bays_of(map, all, source);
  std::vector<std::optional<Position>> bay_from(map.slot_count());
  for (const NativeBay& b : lot.bays) bay_from[map.id_of(b.cell).value] = b.from;
  const Topology g = p.through_bays ? moves_of(map) : moves_of(map, &bay_from);
  for (std::uint32_t a = 0; a < map.slot_count(); ++a) {
    const std::vector<CellId> kept = g.moves_out_of(CellId{a});
    for (const CellId b : all.moves_out_of(CellId{a})) {
      if (std::find(kept.begin(), kept.end(), b) == kept.end()) {
        lot.dropped_edges.insert(sumo::edge_id(map.position_of(CellId{a}), map.position_of(b)));
      }
    }
  }
  check_reachable(map, g, source, lot);
  const auto k = static_cast<std::size_t>(std::max(p.alternatives, 1));
  for (std::uint32_t c = 0; c < map.slot_count(); ++c) {
    const std::vector<CellId> into = g.moves_into(CellId{c});
    if (into.empty()) continue;
    NativeSearch s{map.position_of(CellId{c}), {}, nearest_bays(g.distances_from(CellId{c}), lot, map, k)};
    if (s.bays.empty()) continue;  // an exit: no bay is reachable from it
    for (const CellId from : into) s.from.push_back(map.position_of(from));
    lot.search.push_back(std::move(s));
  }
  return lot;
}

double native_end_s(const std::vector<Arrival>& arrivals, const NativeParams& p) {
  double last = 0.0;
  for (const Arrival& a : arrivals) last = std::max(last, a.t_s + a.dwell_s);
  const double end = std::ceil(last + p.drain_s);
  return p.until_s > 0.0 ? std::min(end, p.until_s) : end;
}

std::string native_additional_xml(const NativeLot& lot, const NativeParams& p, double end_s) {
  std::string out = fmt::format(
      "<!-- afada parking native: a parkingArea of one space per bay; a rerouter on the edges into every cell\n"
      "     whose alternatives are the {} bays nearest to it by route (SUMO's parking search, visible={}) -->\n"
      "<additional>\n",
      p.alternatives, p.visible);
  for (const NativeBay& b : lot.bays) {
    out += fmt::format(
        R"(    <parkingArea id="{}" lane="{}_0" startPos="0.00" endPos="{:.2f}" roadsideCapacity="1" friendlyPos="true"/>)",
        parking_area_id(b.cell), sumo::edge_id(b.from, b.cell), p.cell_size_m);
    out += '\n';
  }
  for (const NativeSearch& s : lot.search) {
    std::string edges;
    for (const Position from : s.from)
      edges += fmt::format("{}{}", edges.empty() ? "" : " ", sumo::edge_id(from, s.cell));
    out += fmt::format("    <rerouter id=\"rr_{}\" edges=\"{}\">\n        <interval begin=\"0\" end=\"{:.0f}\">\n",
                       sumo::junction_id(s.cell), edges, end_s);
    for (const int b : s.bays) {
      out += fmt::format("            <parkingAreaReroute id=\"{}\" visible=\"{}\"/>\n",
                         parking_area_id(lot.bays[static_cast<std::size_t>(b)].cell), p.visible);
    }
    out += "        </interval>\n    </rerouter>\n";
  }
  out += "</additional>\n";
  return out;
}

std::string native_routes_xml(const NativeLot& lot, const std::vector<Arrival>& arrivals, const NativeParams& p) {
  std::string out = fmt::format(
      "<!-- afada parking native: trips from entry to exit (junction-taz), each parking at its first target -->\n"
      "<routes>\n"
      R"(    <vType id="{}" length="{:.2f}" minGap="{:.2f}" maxSpeed="{:.2f}" accel="{:.2f}" decel="{:.2f}" sigma="0" speedDev="0"/>)"
      "\n",
      kType, p.length_m, p.min_gap_m, p.max_speed_mps, p.accel, p.decel);
  Rng targets(p.seed, StreamPurpose::Scenario, kTargetStream);
  for (const Arrival& a : arrivals) {
    const auto entry = static_cast<std::size_t>(a.entry);
    const int bay = p.target == InitialTarget::Random ? static_cast<int>(targets.below(lot.bays.size()))
                                                      : lot.nearest_to_entry[entry];
    out += fmt::format(
        "    <trip id=\"{}\" type=\"{}\" depart=\"{:.3f}\" fromJunction=\"{}\" toJunction=\"{}\">\n"
        "        <stop parkingArea=\"{}\" duration=\"{:.3f}\" parking=\"true\"/>\n    </trip>\n",
        xml_escape(a.id), kType, a.t_s, sumo::junction_id(lot.ports.entries[entry]),
        sumo::junction_id(lot.ports.exits[static_cast<std::size_t>(a.exit)]),
        parking_area_id(lot.bays[static_cast<std::size_t>(bay)].cell), a.dwell_s);
  }
  out += "</routes>\n";
  return out;
}

std::string native_config_xml(const std::string& net_file, const NativeParams& p, double end_s) {
  const std::uint64_t seed = derive_seed(p.seed, StreamPurpose::Scenario, kSumoSeedStream) & 0x7FFFFFFFULL;
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- afada parking native (docs/parking-native.md): replay with `sumo -c native.sumocfg` or\n"
      "     `sumo-gui -c native.sumocfg` in this folder (SUMO_HOME=/usr/share/sumo) -->\n"
      "<configuration>\n"
      "    <input>\n"
      "        <net-file value=\"{}\"/>\n"
      "        <route-files value=\"native.rou.xml\"/>\n"
      "        <additional-files value=\"native.add.xml\"/>\n"
      "        <junction-taz value=\"true\"/>\n"
      "    </input>\n"
      "    <time>\n"
      "        <begin value=\"0\"/>\n"
      "        <end value=\"{:.0f}\"/>\n"
      "        <step-length value=\"{}\"/>\n"
      "    </time>\n"
      "    <processing>\n"
      "        <time-to-teleport value=\"{}\"/>\n"
      "        <collision.action value=\"warn\"/>\n"
      "        <collision.check-junctions value=\"true\"/>\n"
      "    </processing>\n"
      "    <output>\n"
      "{}"
      "        <tripinfo-output value=\"tripinfo.xml\"/>\n"
      "        <tripinfo-output.write-unfinished value=\"true\"/>\n"
      "        <stop-output value=\"stops.xml\"/>\n"
      "        <stop-output.write-unfinished value=\"true\"/>\n"
      "        <summary-output value=\"summary.xml\"/>\n"
      "        <statistic-output value=\"statistics.xml\"/>\n"
      "        <collision-output value=\"collisions.xml\"/>\n"
      "    </output>\n"
      "    <report>\n"
      "        <no-step-log value=\"true\"/>\n"
      "        <duration-log.statistics value=\"true\"/>\n"
      "    </report>\n"
      "    <random_number>\n"
      "        <seed value=\"{}\"/>\n"
      "    </random_number>\n"
      "</configuration>\n",
      net_file, end_s, p.step_s, p.time_to_teleport_s < 0 ? -1.0 : p.time_to_teleport_s,
      p.fcd_period_s > 0.0 ? fmt::format("        <fcd-output value=\"fcd.xml\"/>\n"
                                         "        <device.fcd.period value=\"{}\"/>\n",
                                         p.fcd_period_s)
                           : std::string(),
      seed);
}

// ---- the run ---------------------------------------------------------------------

namespace {

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

// The lot's network with the chosen junction type, built by netconvert as
// sumo::write_network builds afada's (README.md, "afada net"); returns the .net.xml name.
std::string write_native_network(const GridMap& map, const NativeLot& lot, const NativeParams& p,
                                 const NativeRun& run) {
  sumo::NetworkOptions options;
  options.cell_size_m = p.cell_size_m;
  const sumo::NetworkFiles f{run.dir / (run.lot_name + ".nod.xml"), run.dir / (run.lot_name + ".edg.xml"),
                             run.dir / (run.lot_name + ".net.xml")};
  std::string nodes = sumo::nodes_xml(map, options);
  const std::string from = "type=\"unregulated\"", to = fmt::format("type=\"{}\"", p.junction_type);
  for (std::size_t at = nodes.find(from); at != std::string::npos; at = nodes.find(from, at + to.size())) {
    nodes.replace(at, from.size(), to);
  }
  write_file(f.nodes, nodes);
  // The exporter's edges, less those the lot leaves out (moves through bays).
  std::istringstream lines(sumo::edges_xml(map, options));
  std::string edges;
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find(" id=\"");
    const auto end = at == std::string::npos ? at : line.find('"', at + 5);
    if (at == std::string::npos || lot.dropped_edges.count(line.substr(at + 5, end - at - 5)) == 0)
      edges += line + '\n';
  }
  write_file(f.edges, edges);
  sumo::run_netconvert(f, run.dir);
  return f.net.filename().string();
}

nlohmann::json metrics_json(const NativeMetrics& m, const NativeParams& p, const NativeRun& run,
                            const std::string& lot) {
  return {
      {"lot", {{"map", lot}, {"bays", m.bays}}},
      {"demand", {{"source", run.demand}, {"arrivals", m.arrivals}, {"end_s", m.demand_end_s}}},
      {"params",
       {{"seed", p.seed},
        {"junction_type", p.junction_type},
        {"initial_target", to_string(p.target)},
        {"alternatives", p.alternatives},
        {"visible", p.visible},
        {"through_bays", p.through_bays},
        {"step_s", p.step_s},
        {"time_to_teleport_s", p.time_to_teleport_s},
        {"drain_s", p.drain_s},
        {"until_s", p.until_s},
        {"cell_size_m", p.cell_size_m},
        {"fcd_every_s", p.fcd_period_s},
        {"vehicle",
         {{"length_m", p.length_m},
          {"min_gap_m", p.min_gap_m},
          {"max_speed_mps", p.max_speed_mps},
          {"accel", p.accel},
          {"decel", p.decel}}}}},
      {"counts",
       {{"arrivals", m.arrivals},
        {"inserted", m.inserted},
        {"served", m.served},
        {"arrived_without_parking", m.arrived_without_parking},
        {"inside_at_end", m.inside_at_end},
        {"parked_at_end", m.parked_at_end},
        {"queued_at_end", m.queued_at_end},
        {"accounts", m.accounts}}},
      {"throughput_per_h", m.throughput_per_h},
      {"throughput_per_h_second_half", m.throughput_per_h_second_half},
      {"time_to_find_bay_s", stats::to_json(m.search_s)},
      {"time_bay_to_exit_s", stats::to_json(m.exit_s)},
      {"depart_delay_s", stats::to_json(m.depart_delay_s)},
      {"parking_reroutes", stats::to_json(m.reroutes)},
      {"waiting_to_enter", {{"max", m.max_waiting_to_enter}, {"mean", m.mean_waiting_to_enter}}},
      {"occupancy",
       {{"max_parked", m.max_parked},
        {"mean_parked", m.mean_parked},
        {"mean_parked_second_half", m.mean_parked_second_half},
        {"mean_share_second_half", m.bays > 0 ? m.mean_parked_second_half / m.bays : 0.0}}},
      {"checks", {{"bay_overlaps", m.bay_overlaps}}},
      {"sumo",
       {{"teleports", m.teleports},
        {"teleports_jam", m.teleports_jam},
        {"teleports_yield", m.teleports_yield},
        {"teleports_wrong_lane", m.teleports_wrong_lane},
        {"collisions", m.collisions},
        {"warnings", m.sumo_warnings},
        {"exit_status", m.sumo_exit_status},
        {"problem", m.problem},
        {"end_s", m.end_s},
        {"wall_s", m.wall_s}}},
  };
}

}  // namespace

NativeMetrics run_native(const GridMap& map, const std::string& lot_source, const std::vector<Arrival>& arrivals,
                         const NativeParams& p, const NativeRun& run) {
  check_native_params(p);
  const NativeLot lot = native_lot(map, lot_source, p);
  for (const Arrival& a : arrivals) {
    if (a.entry < 0 || a.entry >= static_cast<int>(lot.ports.entries.size()) || a.exit < 0 ||
        a.exit >= static_cast<int>(lot.ports.exits.size())) {
      throw InputError(lot_source, 0, fmt::format("arrival '{}' names an entry or exit the lot does not have", a.id));
    }
  }
  if (arrivals.empty()) throw InputError("command line", 0, "the demand has no arrivals");
  if (p.until_s > 0.0 && p.until_s < run.demand_end_s) {
    throw InputError("command line", 0,
                     fmt::format("--until {}: before the demand ends ({} s); the metrics count the whole demand "
                                 "window, so the run must last at least that long",
                                 p.until_s, run.demand_end_s));
  }
  create_output_folder(run.dir, "--out");
  const double end_s = native_end_s(arrivals, p);
  const std::string net = write_native_network(map, lot, p, run);
  write_file(run.dir / "native.add.xml", native_additional_xml(lot, p, end_s));
  write_file(run.dir / "native.rou.xml", native_routes_xml(lot, arrivals, p));
  write_file(run.dir / "native.sumocfg", native_config_xml(net, p, end_s));
  write_file(run.dir / "arrivals.csv", arrivals_csv(arrivals, lot.ports));
  const auto start = std::chrono::steady_clock::now();
  // No time limit: the run's length is the demand's, and --until bounds it.
  const ChildResult sumo = run_child(sumo::sumo_program({"sumo", "-c", "native.sumocfg"}, run.dir));
  const int status = sumo.status;  // the exit code, or 128 + the signal that ended it
  const std::string& log = sumo.out;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file(run.dir / "sumo.log", log);
  NativeMetrics m;
  m.arrivals = static_cast<int>(arrivals.size());
  m.bays = static_cast<int>(lot.bays.size());
  m.sumo_exit_status = status;
  m.wall_s = wall_s;
  std::string timeline;
  try {
    const NativeOutputs o = read_outputs(run.dir, m);
    summarise(o, run.demand_end_s, m);
    timeline = timeline_csv(o, m.end_s);
  } catch (const std::exception& e) {
    // A crashed sumo leaves truncated outputs: report what happened instead of numbers.
    m.problem = fmt::format("SUMO's outputs could not be read: {}", e.what());
  }
  if (status != 0) m.problem = fmt::format("sumo exited with status {}; see sumo.log. {}", status, m.problem);
  write_file(run.dir / "metrics.json", metrics_json(m, p, run, lot_source).dump(2) + "\n");
  if (!timeline.empty()) write_file(run.dir / "timeline.csv", timeline);
  return m;
}

}  // namespace afada::parking
