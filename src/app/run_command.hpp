// `afada run SCENARIO --out DIR`: one traffic run of a YAML scenario, writing
// DIR/metrics.json and DIR/moves.csv.
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

void add_run_command(CLI::App& app, int& exit_code);

}  // namespace afada
