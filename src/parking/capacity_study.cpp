#include "parking/capacity_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/hash.hpp"
#include "core/input_error.hpp"
#include "core/split.hpp"
#include "parking/parking_report.hpp"
#include "parking/sumo_native.hpp"
#include "sim/demand.hpp"

namespace afada::parking {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxRates = 1000;
constexpr double kMaxRatePerH = 1e7;  // a scenario's parking.rate_per_h bound

double parse_number(const std::string& text, const std::string& option, const std::string& whole) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || !std::isfinite(v)) {
    throw InputError(
        option, 0, fmt::format("'{}' in '{}' is not a number (expected FROM:TO:STEP, e.g. 100:600:100)", text, whole));
  }
  return v;
}

// The queue outside the lot every minute of a native run, from its timeline.csv
// (t_s,parked,waiting_to_enter,in_lot).
std::vector<QueueSample> native_queue(const fs::path& timeline) {
  std::ifstream in(timeline);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read SUMO's timeline", timeline.string()));
  std::vector<QueueSample> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string t, parked, waiting;
    std::getline(fields, t, ',');
    std::getline(fields, parked, ',');
    std::getline(fields, waiting, ',');
    out.push_back({std::stod(t), std::stod(waiting)});
  }
  return out;
}

void apply_queue(const std::vector<QueueSample>& q, const CapacityParams& p, double rate_per_h, CapacityRow& r) {
  const QueueVerdict v = judge_queue(q, p.hours * 3600.0, rate_per_h, p.capacity_rule);
  r.queue_mean = v.mean;
  r.queue_max = v.max;
  r.queue_end = v.end;
  r.queue_slope_per_h = v.slope_per_h;
  r.growing = v.growing;
  r.entered_per_h = (static_cast<double>(r.arrivals) - v.end) / p.hours;
}

CapacityRow afada_row(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p, const fs::path& dir,
                      const CapacityWorldMaker& make_world) {
  Scenario s = capacity_scenario(lot, t, p);
  const double end_s = p.hours * 3600.0;
  TrafficRun::WorldFactory factory;
  if (p.backend != "grid") factory = make_world(s, dir);
  TrafficRun run(std::move(s), factory);
  run.run();
  const ParkingMeasures m = parking_measures(run);
  CapacityRow r;
  r.spec = t;
  std::size_t stuck = 0;
  for (const VehicleSpec& v : run.scenario().vehicles) r.arrivals += v.enter_s < end_s ? 1 : 0;
  for (const VehicleOutcome& v : run.outcomes()) {
    if (v.bay && v.done && v.done_s && *v.done_s < end_s) ++r.served_in_window;
    // Stuck inside the lot: one still waiting outside is the queue's, not a jam.
    stuck += v.no_progress && v.entered_s ? 1 : 0;
  }
  r.served_per_h = static_cast<double>(r.served_in_window) / p.hours;
  std::vector<QueueSample> q;
  for (const OccupancySample& o : occupancy_over_time(run)) q.push_back({o.t_s, static_cast<double>(o.queued)});
  apply_queue(q, p, t.rate_per_h, r);
  if (m.time_to_find_bay_s.n > 0) {
    r.search_mean_s = m.time_to_find_bay_s.mean;
    r.search_median_s = m.time_to_find_bay_s.median;
  }
  r.knots = run.deadlocks().deadlocks().size();
  r.open_knots = run.deadlocks().open();
  r.stuck = stuck;
  r.gridlocked = *r.open_knots > 0 || stuck > 0;
  return r;
}

CapacityRow native_row(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p, const fs::path& dir) {
  const DemandDef def = capacity_demand(p, t);
  const LotPorts ports = lot_ports(lot.map, lot.file);
  const std::vector<Arrival> arrivals = poisson_arrivals(def, ports);
  NativeParams np;
  np.seed = t.seed;
  np.drain_s = p.drain_s;
  // A minute past the window at least: SUMO's summary then has the sample at its end.
  np.until_s = def.duration_s + std::max(p.drain_s, 60.0);
  const NativeMetrics n =
      run_native(lot.map, lot.file, arrivals, np,
                 {dir, fs::path(lot.file).stem().string(),
                  fmt::format("Poisson {}/h for {} h, dwell {}, seed {}", t.rate_per_h, p.hours, p.dwell, t.seed),
                  def.duration_s});
  if (!n.problem.empty()) {
    throw std::runtime_error(
        fmt::format("run {} (native, {}, {}/h, seed {}): {}", t.index, lot.file, t.rate_per_h, t.seed, n.problem));
  }
  CapacityRow r;
  r.spec = t;
  r.arrivals = arrivals.size();
  r.served_per_h = n.throughput_per_h;
  r.served_in_window = static_cast<std::size_t>(std::llround(n.throughput_per_h * p.hours));
  apply_queue(native_queue(dir / "timeline.csv"), p, t.rate_per_h, r);
  if (n.search_s.n > 0) {
    r.search_mean_s = n.search_s.mean;
    r.search_median_s = n.search_s.median;
  }
  r.teleports = static_cast<std::size_t>(n.teleports);
  r.gridlocked = n.teleports > 0;
  return r;
}

}  // namespace

std::string to_string(CapacityMethod m) {
  switch (m) {
    case CapacityMethod::Afada: return "afada";
    case CapacityMethod::AfadaMulti: return "afada-multi";
    case CapacityMethod::Native: return "native";
  }
  return "?";
}

CapacityMethod parse_capacity_method(const std::string& text, const std::string& option) {
  for (CapacityMethod m : {CapacityMethod::Afada, CapacityMethod::AfadaMulti, CapacityMethod::Native}) {
    if (text == to_string(m)) return m;
  }
  throw InputError(option, 0, fmt::format("'{}' is not a method: expected afada, afada-multi or native", text));
}

std::vector<double> parse_rates(const std::string& text, const std::string& option) {
  const std::vector<std::string> parts = split(text, ':');
  if (parts.size() != 1 && parts.size() != 3) {
    throw InputError(option, 0, fmt::format("'{}': expected FROM:TO:STEP (e.g. 100:600:100) or one rate", text));
  }
  const double from = parse_number(parts[0], option, text);
  const double to = parts.size() == 3 ? parse_number(parts[1], option, text) : from;
  const double step = parts.size() == 3 ? parse_number(parts[2], option, text) : 1.0;
  if (from <= 0.0 || to > kMaxRatePerH || to < from || step <= 0.0) {
    throw InputError(
        option, 0,
        fmt::format("'{}': expected 0 < FROM <= TO <= {} vehicles per hour and STEP > 0", text, kMaxRatePerH));
  }
  const double count = std::floor((to - from) / step + 1e-9) + 1.0;
  if (count > static_cast<double>(kMaxRates)) {
    throw InputError(option, 0, fmt::format("'{}' makes {:.0f} rates: at most {}", text, count, kMaxRates));
  }
  std::vector<double> rates;
  for (std::size_t k = 0; k < static_cast<std::size_t>(count); ++k) {
    // Rounded to a micro-vehicle per hour: 0.1 steps give 0.3, not 0.30000000000000004.
    rates.push_back(std::round((from + step * static_cast<double>(k)) * 1e6) / 1e6);
  }
  return rates;
}

void check_capacity_params(const CapacityParams& p) {
  if (p.lots.empty()) throw InputError("LOT", 0, "give at least one lot");
  for (std::size_t i = 0; i < p.lots.size(); ++i) {
    if (p.lots[i].find_first_of(",\"\n\r") != std::string::npos) {
      throw InputError("LOT", 0,
                       fmt::format("'{}': a lot's file name may not hold a comma, quote or newline "
                                   "(it is a column of runs.csv)",
                                   p.lots[i]));
    }
    for (std::size_t j = i + 1; j < p.lots.size(); ++j) {
      if (p.lots[i] == p.lots[j]) throw InputError("LOT", 0, fmt::format("{} is given twice", p.lots[i]));
    }
  }
  if (p.rates_per_h.empty()) throw InputError("--rates", 0, "give the demand rates, FROM:TO:STEP");
  if (p.seeds < 1 || p.seeds > 10000) throw InputError("--seeds", 0, fmt::format("{}: expected 1 to 10000", p.seeds));
  if (p.methods.empty()) throw InputError("--methods", 0, "give at least one method");
  for (std::size_t i = 0; i < p.methods.size(); ++i) {
    for (std::size_t j = i + 1; j < p.methods.size(); ++j) {
      if (p.methods[i] == p.methods[j]) {
        throw InputError("--methods", 0, fmt::format("{} is given twice", to_string(p.methods[i])));
      }
    }
  }
  (void)parse_dwell(p.dwell, "--dwell");
  if (!std::isfinite(p.hours) || p.hours <= 0.0 || p.hours > 1000.0 ||
      std::abs(p.hours * 60.0 - std::round(p.hours * 60.0)) > 1e-9) {
    throw InputError(
        "--hours", 0,
        fmt::format("{}: expected hours above 0, at most 1000, in whole minutes (e.g. 0.25, 1, 1.5)", p.hours));
  }
  if (!std::isfinite(p.drain_s) || p.drain_s < 0.0 || p.drain_s > 1e6) {
    throw InputError("--drain", 0, fmt::format("{}: expected seconds from 0 to 1e6", p.drain_s));
  }
  if (p.backend != "sumo" && p.backend != "grid") throw InputError("--backend", 0, "expected sumo or grid");
  if (p.rule != "priority" && p.rule != "random" && p.rule != "inherit") {
    throw InputError("--rule", 0, fmt::format("'{}': expected priority, random or inherit", p.rule));
  }
}

std::vector<CapacityRunSpec> plan_capacity_runs(const CapacityParams& p) {
  std::vector<CapacityRunSpec> plan;
  for (std::size_t lot = 0; lot < p.lots.size(); ++lot) {
    for (double rate : p.rates_per_h) {
      for (std::size_t rep = 1; rep <= p.seeds; ++rep) {
        for (CapacityMethod m : p.methods) {
          plan.push_back({plan.size(), lot, rate, rep, p.first_seed + rep - 1, m});
        }
      }
    }
  }
  return plan;
}


std::vector<StudyLot> load_lots(const CapacityParams& p) {
  std::vector<StudyLot> lots;
  bool native = false;
  for (CapacityMethod m : p.methods) native = native || m == CapacityMethod::Native;
  for (const std::string& file : p.lots) {
    const std::string text = read_input_file(file, "lot");
    StudyLot lot{file, GridMap::parse(text, file), fnv1a64_hex(text)};
    (void)lot_ports(lot.map, file);
    if (native) (void)native_lot(lot.map, file, NativeParams{});
    lots.push_back(std::move(lot));
  }
  return lots;
}

DemandDef capacity_demand(const CapacityParams& p, const CapacityRunSpec& t) {
  DemandDef def;
  def.rate_per_h = t.rate_per_h;
  def.duration_s = p.hours * 3600.0;
  def.dwell = parse_dwell(p.dwell, "--dwell");
  def.seed = t.seed;
  check_demand_def(def);
  return def;
}

Scenario capacity_scenario(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p) {
  Scenario s;
  s.source = "afada parking capacity";
  s.name = fmt::format("capacity-{}", t.index);
  s.map_file = fs::absolute(lot.file);
  s.map = lot.map;
  s.seed = t.seed;
  s.backend = parse_backend(p.backend, "--backend");
  s.backend_given = true;
  s.duration_s = p.hours * 3600.0 + p.drain_s;
  ReservationParams& rp = s.network.reservation;
  rp.set_horizon(t.method == CapacityMethod::AfadaMulti ? 4 : 1);
  rp.tie_break = p.rule == "inherit"  ? ReservationParams::TieBreak::Inherit
                 : p.rule == "random" ? ReservationParams::TieBreak::Random
                                      : ReservationParams::TieBreak::Priority;
  rp.book_bays = rp.tie_break == ReservationParams::TieBreak::Inherit;
  Scenario::Parking parking;
  parking.search = BaySearch::Gradient;
  parking.demand = capacity_demand(p, t);
  parking.any_exit = true;
  const LotPorts ports = lot_ports(s.map, lot.file);
  s.vehicles = parking_vehicles(parking, ports, poisson_arrivals(parking.demand, ports));
  s.parking = parking;
  finalize_scenario(s);
  return s;
}

CapacityRow run_capacity_run(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p,
                             const fs::path& dir, const CapacityWorldMaker& make_world) {
  const auto wall0 = std::chrono::steady_clock::now();
  fs::create_directories(dir);
  CapacityRow r =
      t.method == CapacityMethod::Native ? native_row(lot, t, p, dir) : afada_row(lot, t, p, dir, make_world);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace afada::parking
