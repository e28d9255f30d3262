// `afada net MAP --out DIR`: the map as a SUMO network (nodes, edges, net).
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

void add_net_command(CLI::App& app, int& exit_code);

}  // namespace afada
