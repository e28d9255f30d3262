// Running SUMO's (and Debian's) programs from afada: netconvert, sumo-gui, convert.
#pragma once

#include <string>
#include <utility>

namespace afada::sumo {

// Runs a shell command line; returns its exit status and everything it printed
// (stdout and stderr together). Throws std::runtime_error if it cannot start.
std::pair<int, std::string> run_program(const std::string& command);

// SUMO_HOME for the programs: the environment's, or Debian's /usr/share/sumo.
std::string sumo_home();

}  // namespace afada::sumo
