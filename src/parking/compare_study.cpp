#include "parking/compare_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/input_error.hpp"
#include "parking/parking_report.hpp"

namespace afada::parking {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ReservationParams::TieBreak tie_break_of(const std::string& rule) {
  return rule == "inherit"  ? ReservationParams::TieBreak::Inherit
         : rule == "random" ? ReservationParams::TieBreak::Random
                            : ReservationParams::TieBreak::Priority;
}

// The lot's demand as a scenario's `parking:` section would give it: the same
// arrivals (same seed, rate, dwell and choices) as the native run; with the
// exits the cells find, the demand's exit choice is the section's default.
Scenario::Parking afada_parking(const CompareParams& p) {
  const DemandRequest& d = p.demand;
  Scenario::Parking parking;
  parking.search = BaySearch::Gradient;
  parking.demand.seed = d.seed;
  parking.demand.dwell = parse_dwell(d.dwell, "dwell");
  parking.demand.entry_choice = parse_entry_choice(d.entry_choice, "entry_choice");
  parking.any_exit = !p.fixed_exits;
  if (p.fixed_exits) parking.demand.exit_choice = parse_exit_choice(d.exit_choice, "exit_choice");
  if (d.routes_file.empty()) {
    parking.demand.rate_per_h = d.rate_per_h;
    parking.demand.duration_s = d.hours * 3600.0;
  } else {
    parking.routes = fs::absolute(d.routes_file);
  }
  return parking;
}

// The lot as an afada run of the demand, single- or multi-step, lasting the demand
// window and the drain.
Scenario afada_scenario(const CompareParams& p, const GridMap& map, double end_s, bool multi) {
  Scenario s;
  s.source = "afada parking compare";
  s.name = multi ? "compare-multi" : "compare-single";
  s.map_file = fs::absolute(p.demand.lot_file);
  s.map = map;
  s.seed = p.demand.seed;
  s.backend = parse_backend(p.backend, "--backend");
  s.duration_s = end_s + p.drain_s;
  ReservationParams& rp = s.network.reservation;
  rp.set_horizon(multi ? 4 : 1);
  rp.tie_break = tie_break_of(p.rule);
  rp.book_bays = rp.tie_break == ReservationParams::TieBreak::Inherit;
  const Scenario::Parking parking = afada_parking(p);
  const LotPorts ports = lot_ports(s.map, s.map_file.string());
  const std::vector<Arrival> arrivals = parking.routes.empty() ? poisson_arrivals(parking.demand, ports)
                                                               : read_route_file(parking.routes, parking.demand, ports);
  s.vehicles = parking_vehicles(parking, ports, arrivals);
  s.parking = parking;
  finalize_scenario(s);
  return s;
}

std::string afada_method(const CompareParams& p, bool multi) {
  std::string method = multi ? "afada multi-step" : "afada single-step";
  if (p.rule != default_afada_rule()) method += fmt::format(" ({})", p.rule);
  return method;
}

// One afada run of the demand, and its metrics.json.
CompareRow afada_row(const CompareParams& p, const LotDemand& d, Scenario s, bool multi, const CompareWorld& world,
                     const fs::path& dir, std::string& metrics) {
  const auto wall0 = std::chrono::steady_clock::now();
  RowWorld row_world;
  if (p.backend != "grid") row_world = world.make_row(s, dir);
  TrafficRun run(std::move(s), row_world.factory);
  run.run();
  const ParkingMeasures m = parking_measures(run);
  CompareRow r;
  r.method = afada_method(p, multi);
  r.arrivals = m.totals.arrivals;
  r.served = m.totals.served;
  const std::vector<VehicleOutcome> outcomes = run.outcomes();
  std::size_t in_window = 0, stuck = 0;
  for (const VehicleOutcome& v : outcomes) {
    if (v.bay && v.done && v.done_s && *v.done_s < d.end_s) ++in_window;
    stuck += v.no_progress ? 1 : 0;
  }
  r.served_per_h = static_cast<double>(in_window) / (d.end_s / 3600.0);
  if (m.time_to_find_bay_s.n > 0) r.search_mean_s = m.time_to_find_bay_s.mean;
  r.queue_mean = m.entry_queue.mean;
  r.queue_max = static_cast<double>(m.entry_queue.max);
  r.jams = fmt::format("{} deadlocks, {} stuck", run.deadlocks().deadlocks().size(), stuck);
  r.collisions = fmt::format("{}", run.safety().collisions());
  if (row_world.collisions) r.collisions += row_world.collisions(run);
  r.wall_s = seconds_since(wall0);
  metrics = ordered_json{{"parking", parking_metrics(run, m)}}.dump(2) + "\n";
  return r;
}

CompareRow native_row(const NativeMetrics& n, double wall_s) {
  CompareRow r;
  r.method = "SUMO native";
  r.arrivals = static_cast<std::size_t>(n.arrivals);
  r.served = static_cast<std::size_t>(n.served);
  r.served_per_h = n.throughput_per_h;
  if (n.search_s.n > 0) r.search_mean_s = n.search_s.mean;
  r.queue_mean = n.mean_waiting_to_enter;
  r.queue_max = n.max_waiting_to_enter;
  r.jams = fmt::format("{} teleports", n.teleports);
  r.collisions = fmt::format("- / - / {}", n.collisions);
  r.wall_s = wall_s;
  return r;
}

// The bound: an entry lets in at most one vehicle per move time, and nobody is
// served before arriving (time to find a bay: the first bay next to an entry).
CompareRow bound_row(const LotDemand& d, double move_s) {
  CompareRow r;
  r.method = "bound (entry capacity)";
  r.arrivals = d.arrivals.size();
  r.served_per_h = std::min(static_cast<double>(d.arrivals.size()) / (d.end_s / 3600.0),
                            static_cast<double>(d.ports.entries.size()) * 3600.0 / move_s);
  r.search_mean_s = move_s;
  r.queue_mean = 0.0;
  r.queue_max = 0.0;
  r.jams = "-";
  r.collisions = "-";
  return r;
}

ordered_json optional_json(const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); }

ordered_json row_json(const CompareRow& r) {
  return {{"method", r.method},
          {"arrivals", r.arrivals},
          {"served", r.served},
          {"served_per_h", r.served_per_h},
          {"search_mean_s", optional_json(r.search_mean_s)},
          {"entry_queue_mean", optional_json(r.queue_mean)},
          {"entry_queue_max", optional_json(r.queue_max)},
          {"jams", r.jams},
          {"collisions", r.collisions},
          {"wall_clock_s", r.wall_s}};
}

std::string row_md(const CompareRow& r) {
  const auto opt = [](const std::optional<double>& v, const char* f) {
    return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
  };
  const std::string served = r.jams == "-" ? "-" : fmt::format("{} of {}", r.served, r.arrivals);
  return fmt::format("| {} | {} | {:.1f} | {} | {} / {} | {} | {} | {:.1f} s |\n", r.method, served, r.served_per_h,
                     opt(r.search_mean_s, "{:.1f} s"), opt(r.queue_mean, "{:.2f}"), opt(r.queue_max, "{:.0f}"), r.jams,
                     r.collisions, r.wall_s);
}

}  // namespace

ComparePlan plan_compare(const CompareParams& p) {
  ComparePlan plan;
  plan.map = GridMap::read(p.demand.lot_file);
  check_routing_memory(plan.map, p.max_memory, p.demand.lot_file, 0, "");
  if (p.backend != "sumo" && p.backend != "grid") throw InputError("command line", 0, "--backend: sumo or grid");
  plan.demand = make_lot_demand(p.demand, plan.map);
  const double end_s = plan.demand.end_s;
  if (!std::isfinite(p.drain_s) || p.drain_s < 0.0 || end_s + p.drain_s > kMaxCompareTimeS) {
    throw InputError("command line", 0,
                     fmt::format("--drain {}: expected seconds from 0 to {} (the demand window ends at {} s and a run "
                                 "lasts at most {} s)",
                                 p.drain_s, kMaxCompareTimeS - end_s, end_s, kMaxCompareTimeS));
  }
  plan.native.seed = p.demand.seed;
  plan.native.drain_s = p.drain_s;
  check_native_params(plan.native);
  for (const bool multi : {false, true}) plan.afada.push_back(afada_scenario(p, plan.map, end_s, multi));
  return plan;
}

CompareResult run_compare(const CompareParams& p, ComparePlan plan, const CompareWorld& world, const fs::path& dir,
                          const std::function<void(double, double)>& progress) {
  CompareResult r;
  r.demand = std::move(plan.demand);
  r.move_time_s = world.move_time_s;
  for (const bool multi : {false, true}) {
    progress(static_cast<double>(r.rows.size()), 3.0);
    std::string metrics;
    r.rows.push_back(afada_row(p, r.demand, std::move(plan.afada[multi ? 1 : 0]), multi, world,
                               dir / kAfadaRowDirs[multi], metrics));
    r.afada_metrics.push_back(std::move(metrics));
  }
  progress(2.0, 3.0);
  const auto wall0 = std::chrono::steady_clock::now();
  const LotDemand& d = r.demand;
  const NativeMetrics n =
      run_native(plan.map, p.demand.lot_file, d.arrivals, plan.native,
                 {dir / "native", fs::path(p.demand.lot_file).stem().string(), d.description, d.end_s});
  r.rows.push_back(native_row(n, seconds_since(wall0)));
  r.rows.push_back(bound_row(d, r.move_time_s));
  return r;
}

std::string compare_md(const CompareParams& p, const CompareResult& r) {
  const LotDemand& d = r.demand;
  std::string md = fmt::format(
      "# afada parking compare: {}\n\n{} arrivals, {}; backend {} for afada; afada's exits: {}; "
      "served per hour of the demand window ({:.0f} s).\n\n",
      p.demand.lot_file, d.arrivals.size(), d.description, p.backend,
      p.fixed_exits ? "the demand's" : "nearest the bay, as the cells find it", d.end_s);
  md +=
      "| method | served (whole run) | served per hour (demand window) | mean time to find a bay | entry queue mean / "
      "max | deadlocks or "
      "teleports | collisions (afada monitor / our SUMO oracle / SUMO's) | wall |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const CompareRow& row : r.rows) md += row_md(row);
  return md;
}

ordered_json compare_json(const CompareParams& p, const CompareResult& r) {
  ordered_json table = ordered_json::array();
  for (const CompareRow& row : r.rows) table.push_back(row_json(row));
  return {{"lot", p.demand.lot_file},
          {"afada_exits", p.fixed_exits ? "the demand's" : "nearest the bay (cells)"},
          {"demand", r.demand.description},
          {"seed", p.demand.seed},
          {"backend", p.backend},
          {"drain_s", p.drain_s},
          {"bound_move_time_s", r.move_time_s},
          {"rows", table},
          {"note", "wall_clock_s is not deterministic"}};
}

void reserve_compare_outputs(OutputFiles& out, const fs::path& dir) {
  out.reserve(dir / "compare.md", "--out");
  out.reserve(dir / "compare.json", "--out");
  for (const char* row : kAfadaRowDirs) {
    create_output_folder(dir / row, "--out");
    out.reserve(dir / row / "metrics.json", "--out");
  }
}

void add_compare_outputs(OutputFiles& out, const fs::path& dir, const CompareParams& p, const CompareResult& r) {
  for (std::size_t k = 0; k < r.afada_metrics.size(); ++k) {
    out.add(dir / kAfadaRowDirs[k] / "metrics.json", r.afada_metrics[k]);
  }
  out.add(dir / "compare.md", compare_md(p, r));
  out.add(dir / "compare.json", compare_json(p, r).dump(2) + "\n");
}

}  // namespace afada::parking
