#include "parking/sumo_native.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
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
#include "core/xml_text.hpp"
#include "sumo_files/programs.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada::parking {

namespace {

constexpr std::uint64_t kTargetStream = 0x5041524B00000010ULL;  // "PARK" + 0x10: random first targets
constexpr std::uint64_t kSumoSeedStream = 0x5041524B00000011ULL;
constexpr const char* kType = "car";
const std::set<std::string> kJunctionTypes{"priority", "unregulated", "right_before_left", "allway_stop"};

// The directed move graph, cells by CellId.
struct Moves {
  std::vector<std::vector<std::uint32_t>> out, in;
};

// The afada network's moves; without `bay_from`, all of them; with it (indexed by
// CellId, the bay's parking cell), a bay only by the edge pair to and from that cell.
Moves moves_of(const GridMap& map, const std::vector<std::optional<Position>>* bay_from = nullptr) {
  Moves g{std::vector<std::vector<std::uint32_t>>(map.slot_count()),
          std::vector<std::vector<std::uint32_t>>(map.slot_count())};
  const auto keep = [&](Position a, Position b) {
    if (bay_from == nullptr) return true;
    const auto& fa = (*bay_from)[map.id_of(a).value];
    const auto& fb = (*bay_from)[map.id_of(b).value];
    return (!fa || *fa == b) && (!fb || *fb == a);
  };
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      for (const Direction d : kDirections) {
        const Position a{x, y}, b = step(a, d);
        if (!map.has_cell(a) || !map.has_cell(b) || !map.can_move(a, d) || !keep(a, b)) continue;
        g.out[map.id_of(a).value].push_back(map.id_of(b).value);
        g.in[map.id_of(b).value].push_back(map.id_of(a).value);
      }
    }
  }
  return g;
}

// Moves from `source` to every cell (-1: unreachable), along the edges or against them.
std::vector<int> distances(const std::vector<std::vector<std::uint32_t>>& adjacency, std::uint32_t source) {
  std::vector<int> d(adjacency.size(), -1);
  std::deque<std::uint32_t> queue{source};
  d[source] = 0;
  while (!queue.empty()) {
    const std::uint32_t u = queue.front();
    queue.pop_front();
    for (const std::uint32_t v : adjacency[u]) {
      if (d[v] < 0) d[v] = d[u] + 1, queue.push_back(v);
    }
  }
  return d;
}

// Bay indices by distance from a cell (ties in reading order), at most `k`.
std::vector<int> nearest_bays(const std::vector<int>& dist, const NativeLot& lot, const GridMap& map, std::size_t k) {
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
std::vector<NativeBay> bays_of(const GridMap& map, const Moves& all, const std::string& source) {
  std::vector<NativeBay> bays;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (!map.has_cell({x, y}) || map.at({x, y}).kind != CellKind::Bay) continue;
      const auto& in = all.in[map.id_of({x, y}).value];
      if (in.empty()) {
        throw InputError(source, 0, fmt::format("bay {} cannot be entered from any cell", to_string(Position{x, y})));
      }
      bays.push_back({{x, y}, map.position_of(CellId{*std::min_element(in.begin(), in.end())})});
    }
  }
  if (bays.empty()) throw InputError(source, 0, "the lot has no bay (grid character P)");
  return bays;
}

// Every bay reachable from every entry and reaching every exit; the bay nearest each entry.
void check_reachable(const GridMap& map, const Moves& g, const std::string& source, NativeLot& lot) {
  for (const auto& [cells, forward, what] : {std::tuple{&lot.ports.entries, true, "reached from entry"},
                                             std::tuple{&lot.ports.exits, false, "left to exit"}}) {
    for (const Position port : *cells) {
      const std::vector<int> d = distances(forward ? g.out : g.in, map.id_of(port).value);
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
  const Moves all = moves_of(map);
  lot.bays = bays_of(map, all, source);
  std::vector<std::optional<Position>> bay_from(map.slot_count());
  for (const NativeBay& b : lot.bays) bay_from[map.id_of(b.cell).value] = b.from;
  const Moves g = p.through_bays ? all : moves_of(map, &bay_from);
  for (std::uint32_t a = 0; a < all.out.size(); ++a) {
    for (const std::uint32_t b : all.out[a]) {
      if (std::find(g.out[a].begin(), g.out[a].end(), b) == g.out[a].end()) {
        lot.dropped_edges.insert(sumo::edge_id(map.position_of(CellId{a}), map.position_of(CellId{b})));
      }
    }
  }
  check_reachable(map, g, source, lot);
  const auto k = static_cast<std::size_t>(std::max(p.alternatives, 1));
  for (std::uint32_t c = 0; c < g.in.size(); ++c) {
    if (g.in[c].empty()) continue;
    NativeSearch s{map.position_of(CellId{c}), {}, nearest_bays(distances(g.out, c), lot, map, k)};
    if (s.bays.empty()) continue;  // an exit: no bay is reachable from it
    for (const std::uint32_t from : g.in[c]) s.from.push_back(map.position_of(CellId{from}));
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

// ---- SUMO's outputs --------------------------------------------------------------

namespace {

double attr_double(const XmlElement& e, std::string_view name, double fallback = 0.0) {
  const auto v = e.get(name);
  if (!v) return fallback;
  try {
    return std::stod(std::string(*v));
  } catch (const std::exception&) {
    return fallback;
  }
}

int attr_int(const XmlElement& e, std::string_view name) { return static_cast<int>(std::lround(attr_double(e, name))); }

std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{} is missing", p.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SampleStats stats_of(std::vector<double> v) {
  SampleStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.count = static_cast<int>(v.size());
  double sum = 0.0;
  for (const double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  // Nearest rank: the smallest value with at least that share of the sample at or below it.
  const auto rank = [&](double q) {
    return v[static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1];
  };
  s.median = rank(0.5);
  s.p95 = rank(0.95);
  s.max = v.back();
  return s;
}

struct Trip {
  double depart_s = -1.0, depart_delay_s = 0.0, arrival_s = -1.0;
  int reroutes = 0;
};

struct SummaryStep {
  double t_s = 0.0;
  int waiting = 0, running = 0;
};

struct Outputs {
  std::map<std::string, Trip> trips;
  std::vector<Stay> stays;
  std::vector<SummaryStep> summary;
  std::string log;  // sumo.log
};

Outputs read_outputs(const std::filesystem::path& dir, NativeMetrics& m) {
  Outputs o;
  read_xml(file_text(dir / "tripinfo.xml"), (dir / "tripinfo.xml").string(), [&](const XmlElement& e) {
    if (e.tag() != "tripinfo") return;
    const std::string_view vaporized = e.get("vaporized").value_or("");
    o.trips[std::string(e.get("id").value_or(""))] = {attr_double(e, "depart", -1.0), attr_double(e, "departDelay"),
                                                      vaporized == "end" ? -1.0 : attr_double(e, "arrival", -1.0),
                                                      std::max(0, attr_int(e, "rerouteNo") - 1)};
  });
  o.stays = read_stays(file_text(dir / "stops.xml"), (dir / "stops.xml").string());
  read_xml(file_text(dir / "summary.xml"), (dir / "summary.xml").string(), [&](const XmlElement& e) {
    if (e.tag() == "step")
      o.summary.push_back({attr_double(e, "time"), attr_int(e, "waiting"), attr_int(e, "running")});
  });
  read_xml(file_text(dir / "statistics.xml"), (dir / "statistics.xml").string(), [&](const XmlElement& e) {
    if (e.tag() == "vehicles") {
      m.inserted = attr_int(e, "inserted");
      m.inside_at_end = attr_int(e, "running");
      m.queued_at_end = attr_int(e, "waiting") + m.arrivals - attr_int(e, "loaded");
    } else if (e.tag() == "teleports") {
      m.teleports = attr_int(e, "total");
      m.teleports_jam = attr_int(e, "jam");
      m.teleports_yield = attr_int(e, "yield");
      m.teleports_wrong_lane = attr_int(e, "wrongLane");
    } else if (e.tag() == "safety") {
      m.collisions = attr_int(e, "collisions");
    }
  });
  o.log = file_text(dir / "sumo.log");
  return o;
}

// Occupied bays at the start of every minute, with SUMO's count of vehicles
// waiting to enter and in the lot: timeline.csv.
std::string timeline_csv(const Outputs& o, double end_s) {
  std::vector<double> starts, ends;
  for (const Stay& s : o.stays) {
    starts.push_back(s.start_s);
    ends.push_back(s.end_s < 0 ? end_s : s.end_s);
  }
  std::sort(starts.begin(), starts.end());
  std::sort(ends.begin(), ends.end());
  std::string out = "t_s,parked,waiting_to_enter,in_lot\n";
  std::size_t si = 0, ei = 0, step = 0;
  for (double t = 0.0; t <= end_s; t += 60.0) {
    while (si < starts.size() && starts[si] <= t) ++si;
    while (ei < ends.size() && ends[ei] <= t) ++ei;
    while (step + 1 < o.summary.size() && o.summary[step + 1].t_s <= t) ++step;
    const SummaryStep s = o.summary.empty() ? SummaryStep{} : o.summary[step];
    out += fmt::format("{:.0f},{},{},{}\n", t, si - ei, s.waiting, s.running);
  }
  return out;
}

// Occupied bays over time from the stays: the maximum, and time-averages over the
// demand window [0, until) and its second half (after the lot has filled).
void occupancy(const std::vector<Stay>& stays, double end_s, double until_s, NativeMetrics& m) {
  std::vector<std::pair<double, int>> events;
  for (const Stay& s : stays) {
    events.emplace_back(s.start_s, +1);
    events.emplace_back(s.end_s < 0 ? end_s : s.end_s, -1);
  }
  std::sort(events.begin(), events.end());  // a departure (-1) before an arrival at the same time
  const auto mean_over = [&](double from, double to) {
    int now = 0;
    double area = 0.0, last = from;
    for (const auto& [t, change] : events) {
      const double clipped = std::clamp(t, from, to);
      area += now * (clipped - last);
      last = clipped;
      now += change;
    }
    area += now * (to - last);
    return to > from ? area / (to - from) : 0.0;
  };
  int now = 0;
  for (const auto& e : events) m.max_parked = std::max(m.max_parked, now += e.second);
  m.mean_parked = mean_over(0.0, until_s);
  m.mean_parked_second_half = mean_over(until_s / 2.0, until_s);
}

}  // namespace

std::vector<Stay> read_stays(const std::string& xml, const std::string& source) {
  std::vector<Stay> stays;
  read_xml(xml, source, [&](const XmlElement& e) {
    if (e.tag() != "stopinfo" || !e.get("parkingArea")) return;
    stays.push_back({std::string(e.get("id").value_or("")), std::string(*e.get("parkingArea")),
                     attr_double(e, "started"), attr_double(e, "ended", -1.0)});
  });
  return stays;
}

std::vector<std::pair<Stay, Stay>> overlapping_stays(std::vector<Stay> stays) {
  std::sort(stays.begin(), stays.end(), [](const Stay& a, const Stay& b) {
    return std::tie(a.parking_area, a.start_s) < std::tie(b.parking_area, b.start_s);
  });
  std::vector<std::pair<Stay, Stay>> out;
  for (std::size_t i = 1; i < stays.size(); ++i) {
    const Stay& a = stays[i - 1];
    const Stay& b = stays[i];
    // Stays are half-open [start, end): a vehicle may take a bay the moment another leaves it.
    if (a.parking_area == b.parking_area && (a.end_s < 0 || b.start_s < a.end_s)) out.emplace_back(a, b);
  }
  return out;
}

namespace {

// The metrics from what SUMO wrote (counts from statistic-output already in `m`).
void summarise(const Outputs& o, double demand_end_s, NativeMetrics& m) {
  m.demand_end_s = demand_end_s;
  m.end_s = o.summary.empty() ? 0.0 : o.summary.back().t_s;
  std::map<std::string, const Stay*> stay_of;
  for (const Stay& s : o.stays) {
    stay_of.emplace(s.vehicle, &s);
    if (s.end_s < 0) ++m.parked_at_end;
  }
  std::vector<double> search, exit, delay, reroutes;
  int served_in_window = 0, served_in_second_half = 0;
  for (const auto& [id, t] : o.trips) {
    delay.push_back(t.depart_delay_s);
    reroutes.push_back(t.reroutes);
    const auto s = stay_of.find(id);
    if (s != stay_of.end()) search.push_back(s->second->start_s - t.depart_s);
    if (t.arrival_s < 0) continue;
    if (s == stay_of.end()) {
      ++m.arrived_without_parking;
      continue;
    }
    ++m.served;
    exit.push_back(t.arrival_s - s->second->end_s);
    if (t.arrival_s < demand_end_s) ++served_in_window;
    if (t.arrival_s < demand_end_s && t.arrival_s >= demand_end_s / 2.0) ++served_in_second_half;
  }
  m.search_s = stats_of(search);
  m.exit_s = stats_of(exit);
  m.depart_delay_s = stats_of(delay);
  m.reroutes = stats_of(reroutes);
  m.throughput_per_h = demand_end_s > 0 ? served_in_window / (demand_end_s / 3600.0) : 0.0;
  m.throughput_per_h_second_half = demand_end_s > 0 ? served_in_second_half / (demand_end_s / 7200.0) : 0.0;
  double waiting_sum = 0.0;
  for (const SummaryStep& s : o.summary) {
    m.max_waiting_to_enter = std::max(m.max_waiting_to_enter, s.waiting);
    waiting_sum += s.waiting;
  }
  m.mean_waiting_to_enter = o.summary.empty() ? 0.0 : waiting_sum / static_cast<double>(o.summary.size());
  occupancy(o.stays, m.end_s, demand_end_s, m);
  m.bay_overlaps = static_cast<int>(overlapping_stays(o.stays).size());
  m.accounts = m.arrivals == m.served + m.arrived_without_parking + m.inside_at_end + m.queued_at_end;
  for (std::size_t at = o.log.find("Warning:"); at != std::string::npos; at = o.log.find("Warning:", at + 1)) {
    ++m.sumo_warnings;
  }
}

}  // namespace

NativeMetrics read_native_outputs(const std::filesystem::path& dir, const std::vector<Arrival>& arrivals, int bays,
                                  double demand_end_s) {
  NativeMetrics m;
  m.arrivals = static_cast<int>(arrivals.size());
  m.bays = bays;
  summarise(read_outputs(dir, m), demand_end_s, m);
  return m;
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

nlohmann::json stats_json(const SampleStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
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
      {"search_s", stats_json(m.search_s)},
      {"exit_s", stats_json(m.exit_s)},
      {"depart_delay_s", stats_json(m.depart_delay_s)},
      {"parking_reroutes", stats_json(m.reroutes)},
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
    const Outputs o = read_outputs(run.dir, m);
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
