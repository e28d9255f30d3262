#include "sumo/sumo_session.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace afada::sumo {

bool SumoSession::active_ = false;

SumoSession::SumoSession(const std::vector<std::string>& args, const SessionOptions& options)
    : api_(make_api(options.client)) {
  if (active_) throw std::logic_error("SumoSession: one SUMO simulation per process");
  std::vector<std::string> cmd = options.launcher;
  cmd.push_back(options.client == Client::Libsumo ? "sumo" : options.program);
  cmd.insert(cmd.end(), args.begin(), args.end());
  cmd.insert(cmd.end(), options.extra_args.begin(), options.extra_args.end());
  cmd.insert(cmd.end(), {"--time-to-teleport", "-1", "--no-step-log", "true"});
  try {
    api_->start(cmd);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("SUMO did not start: {}", e.what()));
  }
  active_ = true;
}

SumoSession::~SumoSession() {
  try {
    api_->close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): closing must not throw from a destructor
  }
  active_ = false;
}

void SumoSession::step() { api_->step(); }

double SumoSession::time_s() const { return api_->time(); }

std::string SumoSession::version() const {
  const auto [level, name] = api_->version();
  return fmt::format("{} (TraCI API {}, {})", name, level, to_string(api_->client()));
}

}  // namespace afada::sumo
