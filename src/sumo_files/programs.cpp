#include "sumo_files/programs.hpp"

#include <cstdlib>
#include <utility>

namespace afada::sumo {

std::string sumo_home() {
  const char* home = std::getenv("SUMO_HOME");
  return home != nullptr ? home : "/usr/share/sumo";
}

std::string missing_hint(const std::string& program) {
  const std::string name = std::filesystem::path(program).filename().string();
  std::string package;
  if (name == "netconvert" || name == "sumo" || name == "sumo-gui") package = "sumo";
  if (name == "xvfb-run") package = "xvfb";
  if (name == "convert") package = "imagemagick";
  return package.empty() ? "" : "Debian package " + package + ": apt-get install -y " + package;
}

ChildSpec sumo_program(std::vector<std::string> argv, const std::filesystem::path& dir) {
  ChildSpec spec;
  spec.missing_hint = missing_hint(argv.front());
  spec.argv = std::move(argv);
  spec.cwd = dir;
  spec.env = {{"SUMO_HOME", sumo_home()}};
  spec.out = ChildOutput::Capture;
  spec.err = ChildOutput::ToStdout;
  return spec;
}

}  // namespace afada::sumo
