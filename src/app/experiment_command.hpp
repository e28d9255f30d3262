// `afada experiment paper|loss|merge`: the paper's §V evaluation (AFADA against
// self-nav on the three fields, docs/paper-evaluation.md), its message-loss sweep,
// and the merge of shards run apart.
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

void add_experiment_command(CLI::App& app, int& exit_code);

}  // namespace afada
