// Whole traffic runs (Google Benchmark): 100 agents of the movingai random-1 .scen
// on random-32-32-10, grid backend, single- and multi-step reservation. Prints
// vehicle moves per wall second, protocol messages per move, and the run's cost
// against the cells' routing alone over the same simulated time, measured in the
// same process (a ratio, since these machines are noisy). Figures, not pass/fail.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "sim/traffic_run.hpp"

namespace afada {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_Mapf100(benchmark::State& state) {
  Scenario s = read_scenario(AFADA_SOURCE_DIR "/scenarios/mapf-random-32-32-10.yaml");
  s.network.reservation.horizon = static_cast<int>(state.range(0));
  s.duration_s = 600.0;
  finalize_scenario(s);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    TrafficRun run(s);
    run.run();
    const double wall = seconds_since(t0);
    const std::vector<VehicleOutcome> outcomes = run.outcomes();
    std::uint64_t moves = 0;
    for (const auto& o : outcomes) moves += o.steps;
    std::uint64_t protocol = 0;
    for (MessageKind k : {MessageKind::ReserveRequest, MessageKind::ReserveReply, MessageKind::Release,
                          MessageKind::VehicleAsk, MessageKind::Instruction}) {
      protocol += run.network().counts(k).sent;
    }
    // Baseline: the same cells running only routing and heartbeats, as long.
    const auto b0 = std::chrono::steady_clock::now();
    {
      EventQueue queue;
      CellNetwork cells(s.map, s.network, queue);
      cells.boot();
      queue.run_until(from_seconds(run.warmup_s() + run.end_s()));
    }
    const double baseline = seconds_since(b0);
    state.counters["vehicle_moves"] = static_cast<double>(moves);
    state.counters["moves_per_wall_s"] = static_cast<double>(moves) / wall;
    state.counters["protocol_msgs_per_move"] = static_cast<double>(protocol) / static_cast<double>(moves);
    state.counters["done"] =
        static_cast<double>(std::count_if(outcomes.begin(), outcomes.end(), [](const auto& o) { return o.done; }));
    state.counters["sim_s"] = run.warmup_s() + run.end_s();
    state.counters["cost_vs_routing_only"] = wall / baseline;
  }
}
BENCHMARK(BM_Mapf100)->ArgName("horizon")->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace afada

BENCHMARK_MAIN();
