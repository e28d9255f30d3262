// Routing kernels (Google Benchmark): one Algorithm 1 round, a round in which no
// input changed, and full convergence from empty on open grids, with memory per
// cell, and convergence against a yardstick timed in the same run. Figures, not
// pass/fail: see README "Performance".
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>

#include "cells/cell_network.hpp"
#include "core/topology.hpp"
#include "monitors/routing_checker.hpp"

namespace afada {
namespace {

std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  std::size_t resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// The yardstick: every cell's table computed centrally, one Boost.Graph BFS from
// each cell (the ground truth the routing checker uses), in wall seconds, the
// graph's construction left out (the convergence's time includes the floor's).
// This machine's speed drifts by 20% within minutes and more between sessions; a
// convergence time divided by this one, taken right after it, drifts much less.
double all_pairs_bfs_s(const GridMap& map) {
  const Topology topology(map);
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t sum = 0;
  for (std::uint32_t v = 0; v < map.slot_count(); ++v) sum += topology.distances_from(CellId{v}).back();
  benchmark::DoNotOptimize(sum);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct OpenFloor {
  explicit OpenFloor(int side, int threads = 1)
      : map(GridMap::open_grid(side, side)), net(map, params(side, threads), queue) {
    net.boot();
  }
  static CellNetworkParams params(int side, int threads) {
    CellNetworkParams p;
    p.max_diameter = static_cast<std::uint16_t>(4 * side - 2);  // = the default 2 * diameter + 2, without the BFS
    p.routing_threads = threads;
    return p;
  }
  // Runs whole rounds until no table changed for two rounds; returns simulated s.
  double converge() {
    std::uint64_t last = ~0ULL;
    int quiet = 0;
    while (quiet < 2) {
      net.run_until(queue.now() + from_seconds(2.0));
      quiet = net.table_changes() == last ? quiet + 1 : 0;
      last = net.table_changes();
    }
    return to_seconds(queue.now());
  }
  std::size_t table_bytes() const {
    std::size_t b = 0;
    for (std::uint32_t v = 0; v < map.slot_count(); ++v) b += net.cell(CellId{v})->routing().memory_bytes();
    return b;
  }
  GridMap map;
  EventQueue queue;
  CellNetwork net;
};

// Arguments: the side of the square floor, and the routing threads (1, or 2: the
// recomputes on a second core; the same tables, see test_recompute_pipeline.cpp).
void BM_ConvergeFromEmpty(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  double sim_s = 0;
  double rss = 0;
  std::size_t table = 0;
  double beside = 0;
  double here = 0;
  double busy = 0;
  double wall_s = 0;
  double bfs_s = 0;
  for (auto _ : state) {
    malloc_trim(0);  // what earlier floors freed leaves first, not during this one
    const std::size_t before = resident_bytes();
    const auto t0 = std::chrono::steady_clock::now();
    OpenFloor f(side, threads);
    sim_s = f.converge();
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Signed all the same: a figure that wrapped round would look like petabytes.
    rss = static_cast<double>(resident_bytes()) - static_cast<double>(before);
    table = f.table_bytes();
    beside = static_cast<double>(f.net.recomputes_beside());
    here = static_cast<double>(f.net.recomputes_here());
    busy = f.net.recompute_side_busy_s();
    state.PauseTiming();
    bfs_s = all_pairs_bfs_s(f.map);
    // Not timed: the result must be right, or the figure means nothing.
    RoutingChecker check(f.map, f.net.max_diameter());
    check.set_live_cells(f.net.live_mask());
    std::vector<std::uint16_t> dist;
    std::vector<std::uint8_t> next;
    for (std::uint32_t v = 0; v < f.map.slot_count(); ++v) {
      f.net.cell(CellId{v})->routing().export_tables(dist, next);
      if (!check.is_correct(CellId{v}, dist, next)) state.SkipWithError("tables not correct");
    }
    state.ResumeTiming();
  }
  const double cells = static_cast<double>(side) * side;
  state.counters["cells"] = cells;
  state.counters["sim_s_to_quiet"] = sim_s;
  state.counters["table_bytes_per_cell"] = static_cast<double>(table) / cells;
  state.counters["rss_bytes_per_cell"] = rss / cells;
  state.counters["all_pairs_bfs_s"] = bfs_s;
  if (bfs_s > 0)
    state.counters["x_all_pairs_bfs"] = wall_s / bfs_s;  // the convergence's wall time as a multiple of the yardstick's
  if (threads == 2) {  // how the recomputes were shared: on the second core, or the first's while it waited
    state.counters["recomputes_beside"] = beside;
    state.counters["recomputes_here"] = here;
    state.counters["side_busy_s"] = busy;
  }
}
BENCHMARK(BM_ConvergeFromEmpty)
    ->ArgsProduct({{32, 64, 100}, {1, 2}})
    ->ArgNames({"side", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// One round of every cell while the tables are still growing (the first rounds).
void BM_RoundWhileConverging(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  OpenFloor f(side);
  f.queue.run_until(from_seconds(2.0 * side / 2));  // half way: every round changes most tables
  for (auto _ : state) f.queue.run_until(f.queue.now() + from_seconds(2.0));
  state.counters["cells"] = static_cast<double>(side) * side;
}
BENCHMARK(BM_RoundWhileConverging)->Arg(32)->Arg(64)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(3);

// One round of every cell once converged: inputs unchanged, so the recompute is
// skipped and only the broadcasts (shared snapshots) and heartbeats remain.
void BM_RoundNoChange(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  OpenFloor f(side);
  f.converge();
  const auto changes = f.net.table_changes();
  for (auto _ : state) f.queue.run_until(f.queue.now() + from_seconds(2.0));
  if (f.net.table_changes() != changes) state.SkipWithError("a table changed in a quiet round");
  state.counters["cells"] = static_cast<double>(side) * side;
}
BENCHMARK(BM_RoundNoChange)->Arg(32)->Arg(64)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace afada

BENCHMARK_MAIN();
