// `afada parking capacity LOT... --rates FROM:TO:STEP --seeds N --out DIR`: a
// capacity study (parking/capacity_study.hpp), on one machine (--jobs) or in shards
// (--shard I/N) joined by `afada parking capacity-merge`; docs/capacity.md.
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

void add_capacity_commands(CLI::App& parking, int& exit_code);

}  // namespace afada
