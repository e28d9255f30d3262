// Running SUMO's (and Debian's) programs from afada: netconvert, sumo, sumo-gui,
// xvfb-run, convert. They run through core/child_process.hpp, never a shell.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "core/child_process.hpp"

namespace afada::sumo {

// SUMO_HOME for the programs: the environment's, or Debian's /usr/share/sumo.
std::string sumo_home();

// What to install when `program` is missing, e.g. "Debian package sumo: apt-get
// install -y sumo"; empty for a program that is not one of SUMO's or Debian's.
std::string missing_hint(const std::string& program);

// A SUMO program (netconvert, sumo) run in the folder `dir`, with SUMO_HOME set for
// its XML schemas, and stdout and stderr captured together (the shell's 2>&1).
ChildSpec sumo_program(std::vector<std::string> argv, const std::filesystem::path& dir);

// The time netconvert and convert get before they are stopped: far beyond what the
// biggest map or the longest run's frames take; only a hung program reaches it.
inline constexpr std::chrono::milliseconds kToolTimeLimit = std::chrono::minutes(30);

}  // namespace afada::sumo
