#include "parking/native_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/xml_reader.hpp"

namespace afada::parking {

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

}  // namespace

NativeOutputs read_outputs(const std::filesystem::path& dir, NativeMetrics& m) {
  NativeOutputs o;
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
std::string timeline_csv(const NativeOutputs& o, double end_s) {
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
namespace {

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


// The metrics from what SUMO wrote (counts from statistic-output already in `m`).
void summarise(const NativeOutputs& o, double demand_end_s, NativeMetrics& m) {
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
  m.search_s = stats::summarize(search);
  m.exit_s = stats::summarize(exit);
  m.depart_delay_s = stats::summarize(delay);
  m.reroutes = stats::summarize(reroutes);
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


NativeMetrics read_native_outputs(const std::filesystem::path& dir, const std::vector<Arrival>& arrivals, int bays,
                                  double demand_end_s) {
  NativeMetrics m;
  m.arrivals = static_cast<int>(arrivals.size());
  m.bays = bays;
  summarise(read_outputs(dir, m), demand_end_s, m);
  return m;
}

}  // namespace afada::parking
