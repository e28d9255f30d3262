// `afada routing MAP`: run Algorithm 1 on a map, with scripted topology changes and
// channel faults, and report convergence against ground truth.
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

// Registers the subcommand; the returned callback runs it and gives the exit code.
void add_routing_command(CLI::App& app, int& exit_code);

}  // namespace afada
