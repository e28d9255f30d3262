// `afada parking compare`: one lot and one demand four ways, as one table
// (compare.md, compare.json): afada single-step and multi-step (the cells guide the
// cars to bays, parking/parking_report.hpp measures them), SUMO's own parking
// (parking/sumo_native.hpp), and the bound an entry's capacity sets.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/memory_size.hpp"
#include "core/output_files.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"
#include "parking/capacity_study.hpp"
#include "parking/lot_demand.hpp"
#include "parking/sumo_native.hpp"

namespace afada::parking {

// The afada rows' runs last the demand window and the drain, at most this long (a
// scenario's duration_s).
inline constexpr double kMaxCompareTimeS = 1e9;

struct CompareParams {
  DemandRequest demand;
  std::string backend = "sumo";             // world of the afada rows: sumo or grid
  double drain_s = 3600.0;                  // simulated after the demand window, s
  bool fixed_exits = false;                 // afada cars keep the demand's exits (else: the one nearest the bay)
  std::string rule = default_afada_rule();  // the afada rows' traffic rule (a scenario's protocol.tie_break)
  MemoryLimit max_memory;
};

// The world of one afada row when it is not the grid (the app makes SUMO's; the
// core has none).
struct RowWorld {
  TrafficRun::WorldFactory factory;
  // After the run, with it still open: what the world's own oracles counted, as
  // " / OURS / SUMO'S" after the afada monitor's count.
  std::function<std::string(const TrafficRun&)> collisions;
};
struct CompareWorld {
  std::function<RowWorld(Scenario&, const std::filesystem::path& dir)> make_row;
  double move_time_s = 1.0;  // the longest move of one cell, for the bound
};

struct CompareRow {
  std::string method;
  std::size_t arrivals = 0, served = 0;
  double served_per_h = 0.0;  // services completed in the demand window, per hour of it
  std::optional<double> search_mean_s, queue_mean, queue_max;
  std::string jams;        // deadlocks and stuck vehicles, or teleports
  std::string collisions;  // by each oracle
  double wall_s = 0.0;
};

struct CompareResult {
  LotDemand demand;
  double move_time_s = 1.0;      // of the bound
  std::vector<CompareRow> rows;  // afada single, afada multi, SUMO native, the bound
  // Each afada row's metrics.json ({"parking": ...}), single first.
  std::vector<std::string> afada_metrics;
};

// The afada rows' folders below the comparison's.
inline constexpr const char* kAfadaRowDirs[] = {"afada-single", "afada-multi"};

// The comparison checked and ready to run: every option was checked by its own
// name (InputError) before any run, and the afada rows' scenarios are made.
struct ComparePlan {
  GridMap map;
  LotDemand demand;
  NativeParams native;
  std::vector<Scenario> afada;  // single-step, multi-step
};
ComparePlan plan_compare(const CompareParams& p);

// Runs the four rows in `dir`: the afada rows in their folders (kAfadaRowDirs),
// SUMO's native run in dir/native. `progress(done, 3)` before each run.
CompareResult run_compare(const CompareParams& p, ComparePlan plan, const CompareWorld& world,
                          const std::filesystem::path& dir, const std::function<void(double, double)>& progress);

std::string compare_md(const CompareParams& p, const CompareResult& r);
nlohmann::ordered_json compare_json(const CompareParams& p, const CompareResult& r);

// Everything the comparison writes into `dir` (reserve before the run, add after):
// compare.md, compare.json and each afada row's metrics.json.
void reserve_compare_outputs(OutputFiles& out, const std::filesystem::path& dir);
void add_compare_outputs(OutputFiles& out, const std::filesystem::path& dir, const CompareParams& p,
                         const CompareResult& r);

}  // namespace afada::parking
