#include "parking/parking_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/xml_text.hpp"
#include "stats/summary.hpp"

namespace afada::parking {

namespace {

using nlohmann::ordered_json;

// One vehicle's times, scenario time; missing: it did not get that far.
struct Stay {
  double arrive_s = 0.0;
  std::optional<double> entered_s, parked_s, unparked_s, left_s;
};

std::vector<Stay> stays(const TrafficRun& run) {
  std::vector<Stay> out;
  const auto outcomes = run.outcomes();
  const auto& specs = run.scenario().vehicles;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const VehicleOutcome& o = outcomes[i];
    Stay s;
    s.arrive_s = specs[i].enter_s;
    s.entered_s = o.entered_s;
    s.parked_s = o.parked_s;
    s.unparked_s = o.unparked_s;
    if (o.done && specs[i].leave_at_end) s.left_s = o.done_s;
    out.push_back(s);
  }
  return out;
}

std::size_t bay_count(const GridMap& map) {
  std::size_t n = 0;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (map.has_cell({x, y}) && map.at({x, y}).kind == CellKind::Bay) ++n;
    }
  }
  return n;
}

// In [from, to) at time t (to missing: still so at the end).
bool during(double t, std::optional<double> from, std::optional<double> to) {
  return from && *from <= t && (!to || t < *to);
}

struct Counts {
  std::size_t parked = 0, inside = 0, queued = 0;
};
Counts counts_at(const std::vector<Stay>& all, double t) {
  Counts c;
  for (const Stay& s : all) {
    if (during(t, s.parked_s, s.unparked_s ? s.unparked_s : s.left_s)) ++c.parked;
    if (during(t, s.entered_s, s.left_s)) ++c.inside;
    if (s.arrive_s <= t && (!s.entered_s || t < *s.entered_s)) ++c.queued;
  }
  return c;
}

// The counts every `every_s` of scenario time, from 0 to `end_s`.
std::vector<std::pair<double, Counts>> series_of(const std::vector<Stay>& all, double end_s, double every_s) {
  std::vector<std::pair<double, Counts>> out;
  for (std::size_t k = 0;; ++k) {
    const double t = every_s * static_cast<double>(k);
    if (t > end_s + 1e-9) break;
    out.emplace_back(t, counts_at(all, t));
  }
  return out;
}

// Changes of a count (+1, -1) by time, a fall before a rise at the same time.
void sort_steps(std::vector<std::pair<double, int>>& steps) {
  std::sort(steps.begin(), steps.end(),
            [](const auto& a, const auto& b) { return a.first != b.first ? a.first < b.first : a.second < b.second; });
}

// The entry queue as a step function: +1 at an arrival, -1 when let in.
EntryQueue entry_queue_of(const std::vector<Stay>& all, double end) {
  std::vector<std::pair<double, int>> queue;
  for (const Stay& s : all) {
    if (s.arrive_s > end) continue;
    queue.emplace_back(s.arrive_s, +1);
    if (s.entered_s) queue.emplace_back(*s.entered_s, -1);
  }
  sort_steps(queue);
  double area = 0.0, last = 0.0;
  long length = 0;
  EntryQueue q;
  for (const auto& [time, delta] : queue) {
    area += static_cast<double>(length) * (time - last);
    last = time;
    length += delta;
    q.max = std::max(q.max, length);
  }
  area += static_cast<double>(length) * std::max(0.0, end - last);
  q.mean = end > 0 ? area / end : 0.0;
  return q;
}

ordered_json throughput_json(const ParkingTotals& t, double end_s) {
  const double hours = end_s / 3600.0;
  const auto per_h = [hours](std::size_t n) { return hours > 0 ? static_cast<double>(n) / hours : 0.0; };
  return {{"entered", per_h(t.entered)}, {"parked", per_h(t.parked)}, {"served", per_h(t.served)}};
}

// Occupancy over time, as in occupancy.csv: one column per count.
ordered_json over_time_json(const std::vector<Stay>& all, double end_s) {
  ordered_json over_time = {{"every_s", kOccupancyEveryS}};
  std::vector<double> times;
  std::vector<std::size_t> parked, inside, queued;
  for (const auto& [time, c] : series_of(all, end_s, kOccupancyEveryS)) {
    times.push_back(time);
    parked.push_back(c.parked);
    inside.push_back(c.inside);
    queued.push_back(c.queued);
  }
  over_time["t_s"] = times;
  over_time["parked"] = parked;
  over_time["inside"] = inside;
  over_time["queued"] = queued;
  return over_time;
}

ordered_json occupancy_json(const ParkingTotals& t, const std::vector<Stay>& all, double end_s) {
  return {{"peak", t.peak_occupancy},
          {"peak_share", t.bays > 0 ? static_cast<double>(t.peak_occupancy) / static_cast<double>(t.bays) : 0.0},
          {"over_time", over_time_json(all, end_s)}};
}

// Messages of the vehicles and the reservation protocol (all but routing and
// heartbeats), and all of them, per arrival.
ordered_json messages_json(const CellNetwork& net, std::size_t arrivals) {
  std::uint64_t vehicle_msgs = 0, all_msgs = 0;
  for (std::size_t k = 0; k < kMessageKindCount; ++k) {
    const auto kind = static_cast<MessageKind>(k);
    const std::uint64_t sent = net.counts(kind).sent;
    all_msgs += sent;
    if (kind != MessageKind::Heartbeat && kind != MessageKind::RoutingTable) vehicle_msgs += sent;
  }
  const double per_vehicle = arrivals > 0 ? 1.0 / static_cast<double>(arrivals) : 0.0;
  return {{"vehicle_and_reservation", static_cast<double>(vehicle_msgs) * per_vehicle},
          {"all", static_cast<double>(all_msgs) * per_vehicle}};
}

ParkingTotals totals_of(const std::vector<Stay>& all, double end, const GridMap& map) {
  ParkingTotals t;
  t.bays = bay_count(map);
  std::vector<std::pair<double, int>> changes;  // +1 parks, -1 leaves its bay
  for (const Stay& s : all) {
    if (s.arrive_s > end) continue;
    ++t.arrivals;
    if (s.entered_s) ++t.entered;
    if (s.parked_s) ++t.parked;
    if (s.parked_s && s.left_s) ++t.served;
    if (!s.parked_s && s.left_s) ++t.unserved;
    if (!s.entered_s) ++t.queued;
    if (s.entered_s && !s.left_s) ++t.inside;
    if (s.parked_s) {
      changes.emplace_back(*s.parked_s, +1);
      if (s.unparked_s) changes.emplace_back(*s.unparked_s, -1);
    }
  }
  sort_steps(changes);
  long now = 0;
  for (const auto& [time, delta] : changes) {
    now += delta;
    t.peak_occupancy = std::max(t.peak_occupancy, static_cast<std::size_t>(now));
  }
  return t;
}

}  // namespace

ParkingTotals parking_totals(const TrafficRun& run) { return totals_of(stays(run), run.end_s(), run.scenario().map); }

ParkingMeasures parking_measures(const TrafficRun& run) {
  ParkingMeasures m;
  const double end = run.end_s();
  const std::vector<Stay> all = stays(run);
  m.totals = totals_of(all, end, run.scenario().map);
  std::vector<double> search, to_exit;
  for (const Stay& s : all) {
    if (s.arrive_s > end) continue;
    if (s.entered_s && s.parked_s) search.push_back(*s.parked_s - *s.entered_s);
    if (s.unparked_s && s.left_s) to_exit.push_back(*s.left_s - *s.unparked_s);
  }
  m.entry_queue = entry_queue_of(all, end);
  m.time_to_find_bay_s = stats::summarize(search);
  m.time_bay_to_exit_s = stats::summarize(to_exit);
  return m;
}

ordered_json parking_metrics(const TrafficRun& run) { return parking_metrics(run, parking_measures(run)); }

ordered_json parking_metrics(const TrafficRun& run, const ParkingMeasures& m) {
  const ParkingTotals& t = m.totals;
  const double end = run.end_s();
  return {{"bays", t.bays},
          {"arrivals", t.arrivals},
          {"entered", t.entered},
          {"parked", t.parked},
          {"served", t.served},
          {"unserved", t.unserved},
          {"queued_at_end", t.queued},
          {"inside_at_end", t.inside},
          {"balance_holds", t.arrivals == t.served + t.unserved + t.queued + t.inside},
          {"throughput_per_h", throughput_json(t, end)},
          {"entry_queue", {{"mean", m.entry_queue.mean}, {"max", m.entry_queue.max}}},
          {"time_to_find_bay_s", stats::to_json(m.time_to_find_bay_s)},
          {"time_bay_to_exit_s", stats::to_json(m.time_bay_to_exit_s)},
          {"occupancy", occupancy_json(t, stays(run), end)},
          {"messages_per_vehicle", messages_json(run.network(), t.arrivals)}};
}

std::vector<OccupancySample> occupancy_over_time(const TrafficRun& run, double every_s) {
  std::vector<OccupancySample> out;
  for (const auto& [t, c] : series_of(stays(run), run.end_s(), every_s)) out.push_back({t, c.parked, c.inside, c.queued});
  return out;
}

std::string occupancy_csv(const TrafficRun& run, double every_s) {
  const std::vector<Stay> all = stays(run);
  std::string out = "t_s,parked,inside,queued\n";
  for (const auto& [t, c] : series_of(all, run.end_s(), every_s)) {
    out += fmt::format("{:.0f},{},{},{}\n", t, c.parked, c.inside, c.queued);
  }
  return out;
}

std::string occupancy_svg(const TrafficRun& run, double every_s) {
  const std::vector<Stay> all = stays(run);
  const double end = std::max(run.end_s(), every_s);
  const std::size_t bays = bay_count(run.scenario().map);
  const std::vector<std::pair<double, Counts>> series = series_of(all, end, every_s);
  std::size_t top = std::max<std::size_t>(bays, 1);
  for (const auto& [t, c] : series) top = std::max({top, c.parked, c.queued});
  const double w = 720, h = 360, left = 60, right = 20, topm = 30, bottom = 40;
  const auto X = [&](double t) { return left + (w - left - right) * t / end; };
  const auto Y = [&](double v) { return h - bottom - (h - topm - bottom) * v / static_cast<double>(top); };
  const auto line = [&](auto value, const char* colour) {
    std::string pts;
    for (const auto& [t, c] : series) pts += fmt::format("{:.1f},{:.1f} ", X(t), Y(static_cast<double>(value(c))));
    return fmt::format(R"(<polyline fill="none" stroke="{}" stroke-width="2" points="{}"/>)", colour, pts);
  };
  std::string svg = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{:.0f}" height="{:.0f}" font-family="sans-serif" font-size="12">)"
      "\n",
      w, h);
  svg += fmt::format(R"(<rect width="{:.0f}" height="{:.0f}" fill="white"/>)"
                     "\n",
                     w, h);
  svg += fmt::format(R"(<text x="{:.0f}" y="18">{}: occupancy and entry queue</text>)"
                     "\n",
                     left, xml_escape(run.scenario().name));
  // Axes, the bay count, and ticks every fifth of the way.
  svg += fmt::format(R"(<path d="M{0:.1f},{1:.1f} V{2:.1f} H{3:.1f}" stroke="black" fill="none"/>)"
                     "\n",
                     left, Y(static_cast<double>(top)), Y(0), X(end));
  svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="grey" stroke-dasharray="4 3"/>)"
                     R"(<text x="{:.1f}" y="{:.1f}" fill="grey">{} bays</text>)"
                     "\n",
                     X(0), Y(static_cast<double>(bays)), X(end), Y(static_cast<double>(bays)), X(0) + 4,
                     Y(static_cast<double>(bays)) + 14, bays);
  for (int k = 0; k <= 5; ++k) {
    const double t = end * k / 5.0, v = static_cast<double>(top) * k / 5.0;
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">{:.0f}</text>)", X(t), h - bottom + 16, t);
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="end">{:.0f}</text>)"
                       "\n",
                       left - 6, Y(v) + 4, v);
  }
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">scenario time (s)</text>)"
                     "\n",
                     X(end / 2), h - 6);
  svg += line([](const Counts& c) { return c.parked; }, "#3c82e6") + "\n";
  svg += line([](const Counts& c) { return c.queued; }, "#e6a01e") + "\n";
  svg += fmt::format(R"(<text x="{:.1f}" y="40" fill="#3c82e6">parked</text>)"
                     R"(<text x="{:.1f}" y="56" fill="#e6a01e">queued outside</text>)"
                     "\n",
                     X(end) - 110, X(end) - 110);
  svg += "</svg>\n";
  return svg;
}

std::string parking_summary(const ordered_json& m) {
  const auto secs = [](const ordered_json& j) {
    return j["n"].get<std::size_t>() == 0 ? std::string("-") : fmt::format("{:.1f} s", j["mean"].get<double>());
  };
  return fmt::format(
      "  parking: {} arrivals, {} served ({:.0f} per hour), {} left unserved, {} queued and {} inside at the end\n"
      "  bays {}, peak occupancy {} ({:.0f}%); entry queue mean {:.2f}, max {}; mean time to find a bay {}, "
      "bay to exit {}\n",
      m["arrivals"].get<std::size_t>(), m["served"].get<std::size_t>(), m["throughput_per_h"]["served"].get<double>(),
      m["unserved"].get<std::size_t>(), m["queued_at_end"].get<std::size_t>(), m["inside_at_end"].get<std::size_t>(),
      m["bays"].get<std::size_t>(), m["occupancy"]["peak"].get<std::size_t>(),
      100 * m["occupancy"]["peak_share"].get<double>(), m["entry_queue"]["mean"].get<double>(),
      m["entry_queue"]["max"].get<long>(), secs(m["time_to_find_bay_s"]), secs(m["time_bay_to_exit_s"]));
}

}  // namespace afada::parking
