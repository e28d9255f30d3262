// The wall-clock profiler of SUMO runs: each lap goes to its share, a step handed
// over beside the events leaves the rest as waiting, and the table metrics.json
// keeps under "wall_clock" has its fields in order.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sumo/step_profiler.hpp"

namespace afada {
namespace {

using Share = sumo::StepProfiler::OutsideStep;

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

TEST(StepProfiler, EachLapGoesToItsShare) {
  sumo::StepProfiler p;
  p.mark();
  sleep_ms(5);
  p.lap(&Share::events_s);
  p.time_step([] { sleep_ms(5); });
  p.mark();
  p.lap(&Share::oracle_s);
  EXPECT_GE(p.outside().events_s, 0.004);
  EXPECT_GE(p.in_step_s(), 0.004);
  EXPECT_LT(p.outside().oracle_s, 0.004) << "the step's time is not the oracle's";
  EXPECT_EQ(p.outside().arrivals_s, 0.0);
}

TEST(StepProfiler, ABesideStepLeavesTheRestAsWaiting) {
  sumo::StepProfiler p;
  p.mark();
  sleep_ms(20);
  p.beside_step(0.005, 0.002, 0.003);  // 10 ms of the 20 were the commands, the step and the oracle
  EXPECT_DOUBLE_EQ(p.outside().sumo_commands_s, 0.002);
  EXPECT_DOUBLE_EQ(p.outside().oracle_s, 0.003);
  EXPECT_GE(p.outside().waiting_s, 0.009);
  sumo::StepProfiler q;
  q.mark();
  q.beside_step(1.0, 0.0, 0.0);  // the step took longer than the hand-over: no waiting
  EXPECT_EQ(q.outside().waiting_s, 0.0);
}

TEST(StepProfiler, TheTableHasItsFieldsInOrder) {
  sumo::StepProfiler p;
  EXPECT_EQ(p.since_scenario_s(), 0.0) << "before the scenario begins";
  p.time_step([] { sleep_ms(2); });
  p.begin_scenario(10.0);
  const nlohmann::ordered_json t = p.table({2, 0.5, 1000, 4.0});
  std::vector<std::string> keys;
  for (const auto& [k, v] : t.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"threads", "in_sumo_step_s", "events_beside_sumo_step_s",
                                            "vehicle_steps_per_s", "share_outside_sumo_step", "outside_sumo_step_s",
                                            "after_warmup_s", "share_outside_sumo_step_after_warmup"}));
  EXPECT_EQ(t["threads"], 2);
  EXPECT_DOUBLE_EQ(t["vehicle_steps_per_s"].get<double>(), 250.0);
  EXPECT_DOUBLE_EQ(t["share_outside_sumo_step"].get<double>(), 1.0 - p.in_step_s() / 4.0);
  EXPECT_EQ(t["outside_sumo_step_s"].size(), 5U);
}

// Real-time pacing: SUMO's time runs at most `realtime` times as fast as the wall
// clock from the scenario's start; flat out without it.
TEST(StepProfiler, PacesToTheWallClockFromTheScenariosStart) {
  sumo::StepProfiler paced(10.0);
  paced.begin_scenario(100.0);
  const auto t0 = std::chrono::steady_clock::now();
  paced.pace(100.3);  // 0.3 s of SUMO's time: 30 ms of the wall clock
  EXPECT_GE(sumo::StepProfiler::seconds_since(t0), 0.025);
  sumo::StepProfiler flat;
  flat.begin_scenario(0.0);
  const auto t1 = std::chrono::steady_clock::now();
  flat.pace(1000.0);
  EXPECT_LT(sumo::StepProfiler::seconds_since(t1), 0.5);
}

}  // namespace
}  // namespace afada
