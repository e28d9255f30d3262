#include "sumo/programs.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace afada::sumo {

std::pair<int, std::string> run_program(const std::string& command) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run: " + command);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) output.append(buf.data(), n);
  return {pclose(pipe), output};
}

std::string sumo_home() {
  const char* home = std::getenv("SUMO_HOME");
  return home != nullptr ? home : "/usr/share/sumo";
}

}  // namespace afada::sumo
