// The one owner of libsumo's process-wide simulation (DESIGN.md §3): starts SUMO in
// this process with a command line, steps it, and closes it when destroyed. Every
// other use of libsumo goes through the SUMO adapter in this folder.
#pragma once

#include <string>
#include <vector>

namespace afada::sumo {

class SumoSession {
 public:
  // `args` are SUMO's options (without the program name), e.g. {"-n", "x.net.xml"}.
  // Teleporting is always switched off (--time-to-teleport -1): it hides deadlocks.
  // Throws std::runtime_error with SUMO's message if SUMO refuses to start.
  explicit SumoSession(const std::vector<std::string>& args);
  ~SumoSession();
  SumoSession(const SumoSession&) = delete;
  SumoSession& operator=(const SumoSession&) = delete;

  // Advances SUMO to `until_s` (one step when 0).
  void step(double until_s = 0.0);
  double time_s() const;
  // "SUMO 1.15.0" and the TraCI API level, from the running simulation.
  std::string version() const;

 private:
  static bool active_;  // libsumo allows one simulation per process
};

}  // namespace afada::sumo
