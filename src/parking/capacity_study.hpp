// A capacity study of parking lots (`afada parking capacity`): every lot, demand
// rate, seed and control method run once, each run reproducible alone from its
// row, so that a lot's served-per-hour, entry queue and search time can be read
// against demand, with their spread over seeds, up to where the queue grows without
// bound. Here: the study's parameters, its plan (the runs' order and seeds, shards)
// and one run. The table, the summaries and the merge of shards are in
// parking/capacity_table.hpp; the rule that calls a queue bounded in
// parking/capacity_rule.hpp; docs/capacity.md describes it all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "core/shard.hpp"
#include "parking/capacity_rule.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"

namespace afada::parking {

// The traffic rule of the afada runs unless told otherwise, for `parking compare`
// and `parking capacity` alike: a scenario's default protocol.tie_break.
inline std::string default_afada_rule() { return tie_break_name(ReservationParams{}.tie_break); }

enum class CapacityMethod : std::uint8_t {
  Afada,       // afada single-step reservation
  AfadaMulti,  // afada multi-step (horizon 4)
  Native,      // SUMO's own parking, no afada control (parking/sumo_native.hpp)
};
std::string to_string(CapacityMethod m);  // "afada", "afada-multi", "native"
// "afada", "afada-multi" or "native"; InputError naming `option` otherwise.
CapacityMethod parse_capacity_method(const std::string& text, const std::string& option);

struct CapacityParams {
  std::vector<std::string> lots;    // the lots' map files, as given (relative to the working folder)
  std::vector<double> rates_per_h;  // demand rates, increasing (parse_rates)
  std::size_t seeds = 3;            // runs per lot, rate and method
  std::uint64_t first_seed = 1;     // repetition k (1-based) has seed first_seed + k - 1, for every rate and method
  std::vector<CapacityMethod> methods = {CapacityMethod::Afada, CapacityMethod::Native};
  std::string dwell = "exp:1800";  // sim/demand.hpp's dwell forms
  double hours = 1.0;              // the demand window, hours (> 0, whole minutes: the queue is sampled each minute)
  double drain_s = 0.0;            // simulated after the window (the measures are of the window)
  std::string backend = "sumo";    // world of the afada runs: sumo or grid; native is always SUMO
  std::string rule = default_afada_rule();  // afada runs: priority, random or inherit
  CapacityRule capacity_rule;
  Shard shard;  // this process's part of the plan (core/shard.hpp)
};

// "FROM:TO:STEP" (FROM, FROM + STEP, ... up to TO) or one rate "R", vehicles per
// hour, each > 0, at most 1000 of them; InputError naming `option` otherwise.
std::vector<double> parse_rates(const std::string& text, const std::string& option);

// Everything a study needs that can be checked without its lots; InputError naming
// the option.
void check_capacity_params(const CapacityParams& p);

// One run of the plan.
struct CapacityRunSpec {
  std::size_t index = 0;  // 0-based position in the whole plan
  std::size_t lot = 0;    // index into CapacityParams::lots
  double rate_per_h = 0.0;
  std::size_t rep = 1;  // 1-based
  std::uint64_t seed = 1;
  CapacityMethod method = CapacityMethod::Afada;
};

// Every run in index order: lot, rate, repetition, method (the shard not applied).
std::vector<CapacityRunSpec> plan_capacity_runs(const CapacityParams& p);

struct StudyLot {
  std::string file;  // as given
  GridMap map;
  std::string fingerprint;  // FNV-1a 64 of the file's bytes, hex: shards and resumed runs must have read the same
};
// Reads every lot and checks what its runs need (entries, exits; for the native
// method bays SUMO can reach); InputError naming the file.
std::vector<StudyLot> load_lots(const CapacityParams& p);

// What one run measured; all of it in runs.csv but the wall clock.
struct CapacityRow {
  CapacityRunSpec spec;
  std::size_t arrivals = 0;          // in the demand window
  std::size_t served_in_window = 0;  // parked and left within the window
  double served_per_h = 0.0;         // served_in_window per hour of the window
  double entered_per_h = 0.0;        // let in during the window (arrivals - queue_end), per hour of it
  double queue_mean = 0.0, queue_max = 0.0, queue_end = 0.0, queue_slope_per_h = 0.0;  // judge_queue's
  bool growing = false;
  std::optional<double> search_mean_s, search_median_s;  // time to find a bay (none: nobody parked)
  std::optional<std::size_t> knots, open_knots, stuck;   // afada: deadlocks, still open at the end, stuck vehicles
  std::optional<std::size_t> teleports;                  // native: SUMO's
  bool gridlocked = false;
  double wall_s = 0.0;  // not deterministic: wall_clock.json only
};

// The world of an afada run on a non-grid backend, its files in `dir` (the app
// passes the SUMO backend's; the core has none).
using CapacityWorldMaker = std::function<TrafficRun::WorldFactory(Scenario&, const std::filesystem::path& dir)>;

// The run's demand: Poisson arrivals at `rate` for the window, seeded by the run.
DemandDef capacity_demand(const CapacityParams& p, const CapacityRunSpec& t);

// The afada run's scenario, typed: the lot, the demand's vehicles (each leaves by
// the exit nearest its bay, as the cells find it), single- or multi-step, the rule,
// the window plus drain_s.
Scenario capacity_scenario(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p);

// Runs `t` with its files under `dir` (created; the caller removes it) and
// measures it. std::runtime_error if SUMO failed.
CapacityRow run_capacity_run(const StudyLot& lot, const CapacityRunSpec& t, const CapacityParams& p,
                             const std::filesystem::path& dir, const CapacityWorldMaker& make_world);

}  // namespace afada::parking
