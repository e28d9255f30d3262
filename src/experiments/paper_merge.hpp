// `afada experiment merge`: the output folders of the N shards of one paper
// experiment (core/shard.hpp) read back and checked against the plan, so that the
// merged outputs are those one whole run would have written (docs/paper-evaluation.md).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/shard.hpp"
#include "experiments/paper_experiment.hpp"

namespace afada {

// One shard's output folder, read back for `afada experiment merge`.
using ShardOutput = ShardFolder<TrialResult>;  // the record: summary.json
ShardOutput read_shard(const std::filesystem::path& dir);

struct MergedShards : MergedPlan<ExperimentParams, TrialResult> {
  nlohmann::ordered_json shards_wall_clock;  // each shard's, in shard order
};
// Checks that the shards are all N of one run (same command and parameters, each
// index once) and that their rows are exactly the plan's; InputError otherwise.
MergedShards merge_shards(const std::vector<ShardOutput>& shards);

}  // namespace afada
