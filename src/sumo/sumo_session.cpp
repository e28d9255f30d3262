#include "sumo/sumo_session.hpp"

#include <fmt/format.h>
#include <libsumo/libsumo.h>

#include <stdexcept>

namespace afada::sumo {

bool SumoSession::active_ = false;

SumoSession::SumoSession(const std::vector<std::string>& args) {
  if (active_) throw std::logic_error("SumoSession: libsumo runs one simulation per process");
  std::vector<std::string> cmd{"sumo"};
  cmd.insert(cmd.end(), args.begin(), args.end());
  cmd.insert(cmd.end(), {"--time-to-teleport", "-1", "--no-step-log", "true"});
  try {
    libsumo::Simulation::start(cmd);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("SUMO did not start: {}", e.what()));
  }
  active_ = true;
}

SumoSession::~SumoSession() {
  try {
    libsumo::Simulation::close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): closing must not throw from a destructor
  }
  active_ = false;
}

void SumoSession::step(double until_s) { libsumo::Simulation::step(until_s); }

double SumoSession::time_s() const { return libsumo::Simulation::getTime(); }

std::string SumoSession::version() const {
  const auto [api, name] = libsumo::Simulation::getVersion();
  return fmt::format("{} (TraCI API {})", name, api);
}

}  // namespace afada::sumo
