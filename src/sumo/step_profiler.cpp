#include "sumo/step_profiler.hpp"

#include <algorithm>
#include <thread>

namespace afada::sumo {

void StepProfiler::lap(double OutsideStep::*share) {
  const auto now = Clock::now();
  outside_.*share += std::chrono::duration<double>(now - mark_).count();
  mark_ = now;
}

void StepProfiler::beside_step(double in_step_s, double commands_s, double oracle_s) {
  const auto now = Clock::now();
  const double both = std::chrono::duration<double>(now - mark_).count();
  mark_ = now;
  outside_.sumo_commands_s += commands_s;
  outside_.oracle_s += oracle_s;
  outside_.waiting_s += std::max(0.0, both - in_step_s - commands_s - oracle_s);
}

void StepProfiler::begin_scenario(double sumo_s) {
  scenario_begun_ = true;
  begun_sumo_s_ = sumo_s;
  begun_wall_ = Clock::now();
  in_step_at_begin_s_ = in_step_s_;
}

void StepProfiler::pace(double sumo_s) const {
  if (!(realtime_ > 0.0) || !scenario_begun_) return;
  std::this_thread::sleep_until(begun_wall_ + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>((sumo_s - begun_sumo_s_) / realtime_)));
}

nlohmann::ordered_json StepProfiler::table(const RunFigures& run) const {
  const double scenario_s = since_scenario_s();
  return {{"threads", run.threads},
          {"in_sumo_step_s", in_step_s_},
          {"events_beside_sumo_step_s", run.beside_step_s},
          {"vehicle_steps_per_s", static_cast<double>(run.vehicle_steps) / run.wall_s},
          {"share_outside_sumo_step", 1.0 - in_step_s_ / run.wall_s},
          {"outside_sumo_step_s",
           {{"events", outside_.events_s},
            {"waiting_for_events", outside_.waiting_s},
            {"sumo_commands", outside_.sumo_commands_s},
            {"oracle", outside_.oracle_s},
            {"arrivals_and_pictures", outside_.arrivals_s}}},
          {"after_warmup_s", scenario_s},
          {"share_outside_sumo_step_after_warmup",
           scenario_s > 0.0 ? 1.0 - in_step_since_scenario_s() / scenario_s : 0.0}};
}

}  // namespace afada::sumo
