// The one owner of the running SUMO simulation (docs/sumo-backend.md, "libsumo or
// libtraci"): starts SUMO with a command line through a client (libsumo in this
// process, or libtraci with `sumo` or `sumo-gui` as a child process), steps it,
// and closes it when destroyed. Every other use of SUMO goes through the SUMO
// adapter in this folder.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sumo/sumo_api.hpp"

namespace afada::sumo {

struct SessionOptions {
  Client client = Client::Libsumo;
  // libtraci only: the program, and what runs it (e.g. {"xvfb-run", "-a"} for a
  // sumo-gui without a display).
  std::string program = "sumo";
  std::vector<std::string> launcher;
  std::vector<std::string> extra_args;  // the program's own, e.g. sumo-gui's --start
};

class SumoSession {
 public:
  // `args` are SUMO's options (without the program name), e.g. {"-n", "x.net.xml"}.
  // Teleporting is always switched off (--time-to-teleport -1): it hides deadlocks.
  // Throws std::runtime_error with SUMO's message if SUMO refuses to start.
  explicit SumoSession(const std::vector<std::string>& args, const SessionOptions& options = {});
  ~SumoSession();
  SumoSession(const SumoSession&) = delete;
  SumoSession& operator=(const SumoSession&) = delete;

  // Advances SUMO by one step.
  void step();
  double time_s() const;
  // "SUMO 1.15.0 (TraCI API 20, libsumo)", from the running simulation.
  std::string version() const;
  SumoApi& api() const { return *api_; }

 private:
  static bool active_;  // libsumo allows one simulation per process; so do we for both clients
  std::unique_ptr<SumoApi> api_;
};

}  // namespace afada::sumo
