// Shards: one plan of runs (the paper experiment's trials, the capacity study's
// runs) spread over machines, each machine running one part, and the parts put
// back in order when their folders are merged (docs/paper-evaluation.md, docs/capacity.md).
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace afada {

// A part of a plan of runs, to spread a sweep over machines: shard I of N (1-based)
// runs the runs whose index (0-based, the `index` column) satisfies index % N == I - 1.
struct Shard {
  std::size_t index = 1;
  std::size_t count = 1;
  bool whole() const { return count == 1; }
};
// "I/N" with 1 <= I <= N; InputError naming `option` otherwise.
Shard parse_shard(const std::string& text, const std::string& option);
bool in_shard(std::size_t trial_index, const Shard& shard);

// One shard's --out folder read back for a merge: the folder, its JSON record (the
// experiment's summary.json, the capacity study's capacity.json: "parameters",
// "shard" and the rest) and its rows.
template <class Row>
struct ShardFolder {
  std::filesystem::path dir;
  nlohmann::ordered_json record;
  std::vector<Row> rows;
};

// The shards of one plan put together: the parameters they share, read back, and
// every row of the plan in index order.
template <class Params, class Row>
struct MergedPlan {
  nlohmann::ordered_json parameters;
  Params params;  // shard 1/1
  std::vector<Row> rows;
};

// One shard folder as a merge sees it: its folder, the file its "shard" object
// ({"index": I, "count": N}) was read from, and that object.
struct ShardLabel {
  std::filesystem::path dir;
  std::string file;
  nlohmann::ordered_json shard;
};
// The shards of one split in order: for k = 1..N, the position among `shards` of
// shard k/N. InputError (naming the file, or `command` for a missing shard) unless
// every shard of one N is there exactly once.
std::vector<std::size_t> order_shards(const std::vector<ShardLabel>& shards, const std::string& command);

}  // namespace afada
