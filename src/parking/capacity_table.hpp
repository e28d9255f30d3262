// A capacity study's table and what is read from it (docs/capacity.md): runs.csv
// (one row per run, written and read back to the same bytes), capacity.json and
// capacity.md (per lot, method and rate the median and range over seeds; each
// method's capacity by parking/capacity_rule.hpp), the curves, and the merge of a
// study's shards into the outputs of one whole run.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/shard.hpp"
#include "parking/capacity_study.hpp"

namespace afada::parking {

// runs.csv: index,lot,rate_per_h,rep,seed,method,backend,rule,arrivals,
// served_in_window,served_per_h,entered_per_h,queue_mean,queue_max,queue_end,queue_slope_per_h,
// growing,search_mean_s,search_median_s,knots,open_knots,stuck,teleports,gridlocked
// (and wall_s when `with_wall`: the work folder's rows only); empty where a method
// has no such measure; numbers as the shortest decimals that read back exactly.
std::string runs_csv(const std::vector<CapacityRow>& rows, const CapacityParams& p, bool with_wall = false);
// Reads runs.csv (with or without wall_s) of the study `p`: every row must be one
// of its plan's runs, as planned; InputError naming `source` and the line.
std::vector<CapacityRow> parse_runs_csv(const std::string& text, const std::string& source, const CapacityParams& p);

// capacity.json's "parameters": every effective value, the lots' fingerprints, the
// rule's thresholds; the same for every shard of one study (no shard, no jobs).
nlohmann::ordered_json capacity_parameters(const CapacityParams& p, const std::vector<StudyLot>& lots);
// The study back from its parameters (shard 1/1); InputError naming `source`.
CapacityParams capacity_params_from_json(const nlohmann::ordered_json& parameters, const std::string& source);

struct CapacityOutputs {
  std::string runs_csv;
  nlohmann::ordered_json capacity;  // capacity.json
  std::string capacity_md;
  std::vector<std::pair<std::string, std::string>> plots;  // file name, SVG
};
// Everything but the wall clock, from the rows of p's shard, in index order.
CapacityOutputs capacity_outputs(const nlohmann::ordered_json& parameters, const CapacityParams& p,
                                 const std::vector<CapacityRow>& rows);

// One shard's --out folder, read back for `afada parking capacity-merge`.
using CapacityShard = ShardFolder<CapacityRow>;
CapacityShard read_capacity_shard(const std::filesystem::path& dir);

using MergedCapacity = MergedPlan<CapacityParams, CapacityRow>;
// Checks that the shards are all N of one study (same parameters, each shard
// once) and that their rows are the plan's, each run once; InputError otherwise.
MergedCapacity merge_capacity_shards(const std::vector<CapacityShard>& shards);

}  // namespace afada::parking
