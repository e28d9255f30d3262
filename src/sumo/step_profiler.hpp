// Where a SUMO run's wall time goes: inside SUMO's step, and outside it by share
// (events, waiting, commands, the oracle, arrivals), and since the scenario began.
// Wall clock, so not deterministic: reported apart from the results (metrics.json's
// "wall_clock"). It also paces a run to the wall clock when asked (--gui).
#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>

namespace afada::sumo {

class StepProfiler {
 public:
  using Clock = std::chrono::steady_clock;
  // Where the wall time outside SUMO's step went, in seconds.
  struct OutsideStep {
    double events_s = 0.0;         // events this thread ran itself (not beside a step)
    double waiting_s = 0.0;        // for the side thread's events, after SUMO's step was done
    double sumo_commands_s = 0.0;  // moves, inserts and removals sent to SUMO (libsumo's own work included)
    double oracle_s = 0.0;         // reading SUMO after the step: news, footprints, SUMO's collisions
    double arrivals_s = 0.0;       // arrivals reported, cells painted, frames, real-time pacing
  };
  // What the run around the profiler adds to its table.
  struct RunFigures {
    int threads = 1;
    double beside_step_s = 0.0;  // the side thread's events beside SUMO's steps
    std::uint64_t vehicle_steps = 0;
    double wall_s = 0.0;  // the whole run's
  };

  // `realtime` > 0: from the scenario's start, SUMO's time runs at most that many
  // times as fast as the wall clock (pace); 0: flat out.
  explicit StepProfiler(double realtime = 0.0) : realtime_(realtime) {}

  // Laps: the time since the last mark (or lap) is charged to one share.
  void mark() { mark_ = Clock::now(); }
  void lap(double OutsideStep::*share);
  // SUMO's step, timed.
  template <typename Step>
  void time_step(Step&& step) {
    const auto t0 = Clock::now();
    step();
    in_step_s_ += seconds_since(t0);
  }
  // A step handed over beside the events: the lap since the mark took the
  // commands', the step's (`in_step_s`) and the oracle's time, then whatever the
  // events took longer (waiting).
  void beside_step(double in_step_s, double commands_s, double oracle_s);
  static double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  void begin_scenario(double sumo_s);
  // With `realtime`, waits until the wall clock has caught up with SUMO's `sumo_s`.
  void pace(double sumo_s) const;

  double in_step_s() const { return in_step_s_; }
  const OutsideStep& outside() const { return outside_; }
  // The same since the scenario began (after the routing warm-up), up to now.
  double since_scenario_s() const { return scenario_begun_ ? seconds_since(begun_wall_) : 0.0; }
  double in_step_since_scenario_s() const { return in_step_s_ - in_step_at_begin_s_; }

  // The table of metrics.json's "wall_clock" for a SUMO run.
  nlohmann::ordered_json table(const RunFigures& run) const;

 private:
  double realtime_;
  Clock::time_point mark_ = Clock::now();
  double in_step_s_ = 0.0;
  OutsideStep outside_;
  bool scenario_begun_ = false;
  double begun_sumo_s_ = 0.0;
  double in_step_at_begin_s_ = 0.0;
  Clock::time_point begun_wall_;
};

}  // namespace afada::sumo
