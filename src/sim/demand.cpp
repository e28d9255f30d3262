#include "sim/demand.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <exception>
#include <limits>
#include <map>

#include "core/input_error.hpp"
#include "core/xml_reader.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada::parking {

namespace {

// Streams of StreamPurpose::Scenario: one per purpose, so that (say) another dwell
// distribution leaves the arrival times unchanged.
constexpr std::uint64_t kStreamBase = 0x5041524B00000000ULL;  // "PARK"
constexpr std::uint64_t kHeadwayStream = kStreamBase + 1;
constexpr std::uint64_t kEntryStream = kStreamBase + 2;
constexpr std::uint64_t kExitStream = kStreamBase + 3;
constexpr std::uint64_t kDwellStream = kStreamBase + 4;
constexpr std::uint64_t kFlowStream = kStreamBase + 5;  // probability and exp() flows, file order

constexpr const char* kDwellForms = "fixed:SECONDS, exp:MEAN, uniform:MIN:MAX or lognormal:MEAN:SIGMA";
constexpr std::int64_t kDay_ms = 86'400'000;
constexpr std::size_t kMaxFlowDepartures = 10'000'000;

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::int64_t to_ms(double s) { return std::llround(s * 1000.0); }
double ms_to_s(std::int64_t ms) { return static_cast<double>(ms) / 1000.0; }
double round_ms(double s) { return ms_to_s(to_ms(s)); }

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t at = 0;;) {
    const auto next = s.find(sep, at);
    out.push_back(s.substr(at, next == std::string_view::npos ? std::string_view::npos : next - at));
    if (next == std::string_view::npos) return out;
    at = next + 1;
  }
}

}  // namespace

// ---- dwell times ---------------------------------------------------------------

DwellSpec parse_dwell(const std::string& text, const std::string& source) {
  const auto fail = [&](const std::string& what) {
    throw InputError(source, 0, fmt::format("'{}': {}; expected {}", text, what, kDwellForms));
  };
  const std::vector<std::string_view> f = split(text, ':');
  const std::string kind(f[0]);
  std::vector<double> v;
  for (std::size_t i = 1; i < f.size(); ++i) {
    const auto x = to_double(f[i]);
    if (!x) fail(fmt::format("field {} '{}' is not a number of seconds", i + 1, f[i]));
    v.push_back(*x);
  }
  const auto want = [&](std::size_t n, const char* form) {
    if (v.size() != n)
      fail(fmt::format("{} takes {} value{} ({}), got {}", kind, n, n == 1 ? "" : "s", form, v.size()));
  };
  DwellSpec d;
  if (kind == "fixed") {
    want(1, "fixed:SECONDS");
    if (v[0] < 0.0) fail("field 2: a fixed dwell must be >= 0");
    d = {DwellKind::Fixed, v[0], 0.0, 0.0, 0.0};
  } else if (kind == "exp" || kind == "exponential") {
    want(1, "exp:MEAN");
    if (v[0] <= 0.0) fail("field 2: the mean must be > 0");
    d = {DwellKind::Exponential, v[0], 0.0, 0.0, 0.0};
  } else if (kind == "uniform") {
    want(2, "uniform:MIN:MAX");
    if (v[0] < 0.0) fail("field 2: MIN must be >= 0");
    if (v[1] < v[0]) fail("field 3: MAX must be >= MIN");
    d = {DwellKind::Uniform, (v[0] + v[1]) / 2.0, v[0], v[1], 0.0};
  } else if (kind == "lognormal") {
    want(2, "lognormal:MEAN:SIGMA");
    if (v[0] <= 0.0) fail("field 2: the mean must be > 0");
    if (v[1] <= 0.0 || v[1] > 5.0) fail("field 3: SIGMA (of ln dwell) must be in (0, 5]");
    d = {DwellKind::Lognormal, v[0], 0.0, 0.0, v[1]};
  } else {
    fail(kind.empty() ? std::string("no distribution named") : fmt::format("unknown distribution '{}'", kind));
  }
  return d;
}

std::string dwell_text(const DwellSpec& d) {
  switch (d.kind) {
    case DwellKind::Fixed: return fmt::format("fixed:{}", d.mean_s);
    case DwellKind::Exponential: return fmt::format("exp:{}", d.mean_s);
    case DwellKind::Uniform: return fmt::format("uniform:{}:{}", d.min_s, d.max_s);
    case DwellKind::Lognormal: return fmt::format("lognormal:{}:{}", d.mean_s, d.sigma);
  }
  return "?";
}

double dwell_mean_s(const DwellSpec& d) { return d.kind == DwellKind::Uniform ? (d.min_s + d.max_s) / 2.0 : d.mean_s; }

double draw_dwell_s(const DwellSpec& d, Rng& rng) {
  double s = 0.0;
  switch (d.kind) {
    case DwellKind::Fixed: s = d.mean_s; break;
    case DwellKind::Exponential: s = rng.exponential(d.mean_s); break;
    case DwellKind::Uniform: s = rng.uniform(d.min_s, d.max_s); break;
    case DwellKind::Lognormal:
      s = std::exp(std::log(d.mean_s) - d.sigma * d.sigma / 2.0 + d.sigma * rng.standard_normal());
      break;
  }
  return round_ms(s);
}

// ---- ports and choices ---------------------------------------------------------

LotPorts lot_ports(const GridMap& map, const std::string& source) {
  LotPorts p;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (!map.has_cell({x, y})) continue;
      if (map.at({x, y}).entry) p.entries.push_back({x, y});
      if (map.at({x, y}).exit) p.exits.push_back({x, y});
    }
  }
  if (p.entries.empty()) throw InputError(source, 0, "the lot has no entry (directive `entry X Y`)");
  if (p.exits.empty()) throw InputError(source, 0, "the lot has no exit (directive `exit X Y`)");
  return p;
}

EntryChoice parse_entry_choice(const std::string& text, const std::string& source) {
  if (text == "uniform") return EntryChoice::Uniform;
  if (text == "round-robin") return EntryChoice::RoundRobin;
  throw InputError(source, 0, fmt::format("'{}': expected uniform or round-robin", text));
}

ExitChoice parse_exit_choice(const std::string& text, const std::string& source) {
  if (text == "uniform") return ExitChoice::Uniform;
  if (text == "nearest") return ExitChoice::Nearest;
  throw InputError(source, 0, fmt::format("'{}': expected uniform or nearest", text));
}

std::string to_string(EntryChoice c) { return c == EntryChoice::Uniform ? "uniform" : "round-robin"; }
std::string to_string(ExitChoice c) { return c == ExitChoice::Uniform ? "uniform" : "nearest"; }

void check_demand_def(const DemandDef& d) {
  const std::string src = "command line";
  if (!(d.rate_per_h > 0.0) || !std::isfinite(d.rate_per_h))
    throw InputError(src, 0, "--rate: must be > 0 vehicles per hour");
  if (!(d.duration_s > 0.0) || d.duration_s > 366.0 * 86400.0)
    throw InputError(src, 0, "--hours: must be > 0 and at most a year");
  if (d.rate_per_h * d.duration_s / 3600.0 > 1e7) {
    throw InputError(src, 0, "--rate x --hours: more than 10 million arrivals");
  }
}

namespace {

// Fills in, in time order, what the arrivals left open (entry or exit -1, dwell < 0).
void complete(std::vector<Arrival>& arrivals, const DemandDef& def, const LotPorts& ports) {
  Rng entries(def.seed, StreamPurpose::Scenario, kEntryStream);
  Rng exits(def.seed, StreamPurpose::Scenario, kExitStream);
  Rng dwells(def.seed, StreamPurpose::Scenario, kDwellStream);
  const auto n_entries = static_cast<std::uint64_t>(ports.entries.size());
  for (std::size_t k = 0; k < arrivals.size(); ++k) {
    Arrival& a = arrivals[k];
    if (a.entry < 0) {
      a.entry =
          static_cast<int>(def.entry_choice == EntryChoice::RoundRobin ? k % n_entries : entries.below(n_entries));
    }
    if (a.exit < 0 && def.exit_choice == ExitChoice::Uniform) {
      a.exit = static_cast<int>(exits.below(ports.exits.size()));
    } else if (a.exit < 0) {
      const Position e = ports.entries[static_cast<std::size_t>(a.entry)];
      int best = INT_MAX;
      for (std::size_t i = 0; i < ports.exits.size(); ++i) {
        const int d = std::abs(ports.exits[i].x - e.x) + std::abs(ports.exits[i].y - e.y);
        if (d < best) best = d, a.exit = static_cast<int>(i);
      }
    }
    if (a.dwell_s < 0.0) a.dwell_s = draw_dwell_s(def.dwell, dwells);
  }
}

}  // namespace

std::vector<Arrival> poisson_arrivals(const DemandDef& def, const LotPorts& ports) {
  check_demand_def(def);
  Rng headways(def.seed, StreamPurpose::Scenario, kHeadwayStream);
  const double mean_headway_s = 3600.0 / def.rate_per_h;
  std::vector<Arrival> out;
  for (double t = headways.exponential(mean_headway_s); t < def.duration_s;
       t += headways.exponential(mean_headway_s)) {
    if (round_ms(t) >= def.duration_s) break;
    out.push_back({fmt::format("v{}", out.size()), round_ms(t), -1, -1, -1.0});
  }
  complete(out, def, ports);
  return out;
}

// ---- SUMO route files ------------------------------------------------------------

namespace {

// A <vehicle>, <trip> or <flow> as read, with what its children said.
struct Record {
  std::string tag;
  int line = 0;
  std::map<std::string, std::string, std::less<>> attrs;
  std::vector<std::string> route_edges;   // an inline <route>, or the one it refers to
  std::optional<double> stop_duration_s;  // its first <stop>'s duration
};

class RouteFileReader {
 public:
  RouteFileReader(const std::string& source, const DemandDef& def, const LotPorts& ports)
      : source_(source), def_(def), ports_(ports), flows_(def.seed, StreamPurpose::Scenario, kFlowStream) {}

  void open(const XmlElement& e) {
    const std::string_view tag = e.tag();
    if (current_) {
      if (tag == "route" && e.get("edges")) current_->route_edges = split_edges(*e.get("edges"));
      if (tag == "stop" && !current_->stop_duration_s && e.get("duration")) {
        current_->stop_duration_s = ms_to_s(time_ms(*e.get("duration"), e.line(), "stop", "duration"));
      }
      return;
    }
    if (tag == "route" && e.get("id") && e.get("edges"))
      routes_[std::string(*e.get("id"))] = split_edges(*e.get("edges"));
    if (tag != "vehicle" && tag != "trip" && tag != "flow") return;
    current_.emplace();
    current_->tag = std::string(tag);
    current_->line = e.line();
    for (const char* name : {"id", "depart", "begin", "end", "period", "vehsPerHour", "perHour", "probability",
                             "number", "from", "to", "fromJunction", "toJunction", "route"}) {
      if (const auto v = e.get(name)) current_->attrs[name] = std::string(*v);
    }
    if (const auto r = e.get("route")) {
      const auto it = routes_.find(*r);
      if (it == routes_.end()) fail(e.line(), fmt::format("{}: route '{}' is not defined before it", what(), *r));
      current_->route_edges = it->second;
    }
  }

  void close(std::string_view tag) {
    if (current_ && tag == current_->tag) {
      emit(*current_);
      current_.reset();
    }
  }

  std::vector<Arrival> finish() {
    std::stable_sort(out_.begin(), out_.end(), [](const Arrival& a, const Arrival& b) { return a.t_s < b.t_s; });
    complete(out_, def_, ports_);
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const { throw InputError(source_, line, message); }

  std::string what() const {
    const auto id = current_->attrs.find("id");
    return fmt::format("{} '{}'", current_->tag, id == current_->attrs.end() ? "" : id->second);
  }

  std::optional<std::string_view> attr(const Record& r, std::string_view name) const {
    const auto it = r.attrs.find(name);
    if (it == r.attrs.end()) return std::nullopt;
    return std::string_view(it->second);
  }

  // A SUMO time: seconds, or h:m:s, or d:h:m:s; in ms.
  std::int64_t time_ms(std::string_view text, int line, std::string_view element, std::string_view name) const {
    const std::vector<std::string_view> f = split(text, ':');
    double s = 0.0;
    bool ok = f.size() == 1 || f.size() == 3 || f.size() == 4;
    static constexpr double kUnits[] = {86400.0, 3600.0, 60.0, 1.0};
    for (std::size_t i = 0; ok && i < f.size(); ++i) {
      const auto v = to_double(f[i]);
      ok = v && *v >= 0.0;
      if (ok) s += *v * kUnits[4 - f.size() + i];
    }
    if (!ok) {
      fail(line, fmt::format("{}: {}=\"{}\": expected a time >= 0 in seconds (or h:m:s)", element, name, text));
    }
    return to_ms(s);
  }

  double positive(const Record& r, std::string_view name) const {
    const auto v = to_double(*attr(r, name));
    if (!v || *v <= 0.0)
      fail(r.line, fmt::format("{}: {}=\"{}\": expected a number > 0", what(), name, *attr(r, name)));
    return *v;
  }

  static std::vector<std::string> split_edges(std::string_view edges) {
    std::vector<std::string> out;
    for (std::string_view e : split(edges, ' ')) {
      if (!e.empty()) out.emplace_back(e);
    }
    return out;
  }

  // The index of junction `j` among `cells` (entries or exits), or an error naming both.
  int port(std::string_view j, const std::vector<Position>& cells, bool entry, const std::string& how) const {
    std::string names;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (sumo::junction_id(cells[i]) == j) return static_cast<int>(i);
      names += fmt::format("{}{}", i > 0 ? ", " : "", sumo::junction_id(cells[i]));
    }
    fail(current_->line, fmt::format("{}: {} '{}' is not an {} of the lot (its {}: {})", what(), how, j,
                                     entry ? "entry" : "exit", entry ? "entries" : "exits", names));
  }

  // Junction at one end of an afada edge "c<x>_<y>-c<x>_<y>".
  std::string_view edge_end(std::string_view edge, bool to, const std::string& how) const {
    const auto dash = edge.find('-');
    if (dash == std::string_view::npos) {
      fail(current_->line,
           fmt::format("{}: {} '{}' is not an edge of an afada network (c<x>_<y>-c<x>_<y>)", what(), how, edge));
    }
    return to ? edge.substr(dash + 1) : edge.substr(0, dash);
  }

  int entry_of(const Record& r) const {
    if (const auto j = attr(r, "fromJunction")) return port(*j, ports_.entries, true, "fromJunction");
    if (const auto e = attr(r, "from")) return port(edge_end(*e, false, "from"), ports_.entries, true, "from edge");
    if (!r.route_edges.empty()) {
      return port(edge_end(r.route_edges.front(), false, "route edge"), ports_.entries, true, "route start");
    }
    return -1;
  }

  int exit_of(const Record& r) const {
    if (const auto j = attr(r, "toJunction")) return port(*j, ports_.exits, false, "toJunction");
    if (const auto e = attr(r, "to")) return port(edge_end(*e, true, "to"), ports_.exits, false, "to edge");
    if (!r.route_edges.empty())
      return port(edge_end(r.route_edges.back(), true, "route edge"), ports_.exits, false, "route end");
    return -1;
  }

  void emit(const Record& r) {
    if (!attr(r, "id")) fail(r.line, fmt::format("{}: no id attribute", r.tag));
    const int entry = entry_of(r);
    const int exit = exit_of(r);
    const double dwell = r.stop_duration_s.value_or(-1.0);
    const std::string id(*attr(r, "id"));
    if (const auto [seen, fresh] = lines_of_ids_.emplace(id, r.line); !fresh) {
      fail(r.line, fmt::format("{}: the id was used before, on line {}", what(), seen->second));
    }
    if (r.tag != "flow") {
      const auto depart = attr(r, "depart");
      if (!depart) fail(r.line, fmt::format("{}: no depart attribute", what()));
      out_.push_back({id, ms_to_s(time_ms(*depart, r.line, what(), "depart")), entry, exit, dwell});
      return;
    }
    std::size_t k = 0;
    for (const std::int64_t t : flow_departures_ms(r))
      out_.push_back({fmt::format("{}.{}", id, k++), ms_to_s(t), entry, exit, dwell});
  }

  // A flow's window: begin, end (begin + 24 h when not given, as SUMO) and number (-1: none).
  struct FlowWindow {
    std::int64_t begin_ms = 0, end_ms = 0, number = -1;
    bool has_end = false;
  };

  FlowWindow flow_window(const Record& r) const {
    const bool has_period = attr(r, "period").has_value();
    const bool has_vph = attr(r, "vehsPerHour") || attr(r, "perHour");
    const bool has_prob = attr(r, "probability").has_value();
    FlowWindow w;
    w.has_end = attr(r, "end").has_value();
    if (int(has_period) + int(has_vph) + int(has_prob) > 1) {
      fail(r.line, fmt::format("{}: at most one of period, vehsPerHour/perHour and probability", what()));
    }
    const bool rated = has_period || has_vph || has_prob;
    if (rated && w.has_end && attr(r, "number")) {
      fail(r.line, fmt::format("{}: with a rate, at most one of end and number", what()));
    }
    if (!rated && !attr(r, "number")) {
      fail(r.line, fmt::format("{}: needs period, vehsPerHour, probability or number", what()));
    }
    w.begin_ms = attr(r, "begin") ? time_ms(*attr(r, "begin"), r.line, what(), "begin") : 0;
    w.end_ms = w.has_end ? time_ms(*attr(r, "end"), r.line, what(), "end") : w.begin_ms + kDay_ms;
    if (w.end_ms < w.begin_ms) fail(r.line, fmt::format("{}: end is before begin", what()));
    if (const auto text = attr(r, "number")) {
      const auto n = to_double(*text);
      if (!n || *n < 0 || *n != std::floor(*n) || *n > 1e7) {
        fail(r.line, fmt::format("{}: number=\"{}\": expected a whole number >= 0", what(), *text));
      }
      w.number = static_cast<std::int64_t>(*n);
    }
    return w;
  }

  bool full(const FlowWindow& w, const std::vector<std::int64_t>& t) const {
    return w.number >= 0 && static_cast<std::int64_t>(t.size()) >= w.number;
  }

  // Departure times of a flow, by SUMO 1.15's rules (SUMOVehicleParserHelper,
  // MSInsertionControl); checked against `sumo` itself in test_parking_demand.
  std::vector<std::int64_t> flow_departures_ms(const Record& r) {
    const FlowWindow w = flow_window(r);
    const std::string period(attr(r, "period").value_or(""));
    std::vector<std::int64_t> t;
    // Random flows stop at end, or with number and no end after number of them.
    const std::int64_t until = w.has_end || w.number < 0 ? w.end_ms : std::numeric_limits<std::int64_t>::max();
    if (attr(r, "probability")) {
      // One trial per 1 s step, from the first step at or after begin.
      const double p = probability(r);
      for (std::int64_t s = (w.begin_ms + 999) / 1000 * 1000; s < until && !full(w, t); s += 1000) {
        if (flows_.uniform01() < p) t.push_back(s);
      }
    } else if (period.rfind("exp(", 0) == 0 && period.back() == ')') {
      const auto rate = to_double(std::string_view(period).substr(4, period.size() - 5));
      if (!rate || *rate <= 0.0) {
        fail(r.line, fmt::format("{}: period=\"{}\": expected exp(RATE), RATE > 0 per second", what(), period));
      }
      for (double s = ms_to_s(w.begin_ms) + flows_.exponential(1.0 / *rate); to_ms(s) < until && !full(w, t);
           s += flows_.exponential(1.0 / *rate)) {
        if (t.size() >= kMaxFlowDepartures) fail(r.line, fmt::format("{}: more than 10 million departures", what()));
        t.push_back(to_ms(s));
      }
    } else {
      // Fixed headways: period, 3600 / vehsPerHour, or (end - begin) / number.
      std::int64_t offset = w.number > 0 ? (w.end_ms - w.begin_ms) / w.number : 0;
      if (!period.empty()) offset = time_ms(period, r.line, what(), "period");
      if (const char* vph = attr(r, "vehsPerHour") ? "vehsPerHour" : attr(r, "perHour") ? "perHour" : nullptr) {
        offset = to_ms(3600.0 / positive(r, vph));
      }
      if (w.number != 0 && offset <= 0) fail(r.line, fmt::format("{}: the headway must be > 0", what()));
      const std::int64_t n = w.number >= 0 ? w.number : (w.end_ms - w.begin_ms + offset - 1) / offset;
      if (n > static_cast<std::int64_t>(kMaxFlowDepartures)) {
        fail(r.line, fmt::format("{}: more than 10 million departures", what()));
      }
      for (std::int64_t i = 0; i < n; ++i) t.push_back(w.begin_ms + i * offset);
    }
    return t;
  }

  double probability(const Record& r) const {
    const auto v = to_double(*attr(r, "probability"));
    if (!v || *v <= 0.0 || *v > 1.0) {
      fail(r.line,
           fmt::format("{}: probability=\"{}\": expected a probability in (0, 1]", what(), *attr(r, "probability")));
    }
    return *v;
  }

  const std::string& source_;
  const DemandDef& def_;
  const LotPorts& ports_;
  Rng flows_;
  std::map<std::string, std::vector<std::string>, std::less<>> routes_;
  std::optional<Record> current_;
  std::map<std::string, int, std::less<>> lines_of_ids_;  // vehicle and flow ids: where each was given
  std::vector<Arrival> out_;
};

}  // namespace

std::vector<Arrival> route_file_arrivals(const std::string& xml, const std::string& source, const DemandDef& def,
                                         const LotPorts& ports) {
  RouteFileReader reader(source, def, ports);
  read_xml(
      xml, source, [&](const XmlElement& e) { reader.open(e); }, [&](std::string_view tag) { reader.close(tag); });
  std::vector<Arrival> out = reader.finish();
  if (out.empty()) throw InputError(source, 0, "no <vehicle>, <trip> or <flow> with any departure");
  return out;
}

std::vector<Arrival> read_route_file(const std::filesystem::path& file, const DemandDef& def, const LotPorts& ports) {
  return route_file_arrivals(read_input_file(file, "route"), file.string(), def, ports);
}

std::string arrivals_csv(const std::vector<Arrival>& arrivals, const LotPorts& ports) {
  std::string out = "id,t_s,entry,exit,dwell_s,entry_cell,exit_cell\n";
  for (const Arrival& a : arrivals) {
    std::string id = a.id;
    if (a.id.find_first_of(",\"") != std::string::npos) {  // CSV quoting: "a,b" and "" for "
      std::string quoted(1, '"');
      for (const char c : a.id) quoted.append(c == '"' ? 2 : 1, c);
      quoted += '"';
      id = std::move(quoted);
    }
    out += fmt::format("{},{:.3f},{},{},{:.3f},{},{}\n", id, a.t_s, a.entry, a.exit, a.dwell_s,
                       sumo::junction_id(ports.entries[static_cast<std::size_t>(a.entry)]),
                       sumo::junction_id(ports.exits[static_cast<std::size_t>(a.exit)]));
  }
  return out;
}

}  // namespace afada::parking
