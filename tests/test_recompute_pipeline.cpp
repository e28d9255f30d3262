// The recompute pipeline (cells/recompute_pipeline.hpp) changes where the routing
// rounds' recomputes run, never what they compute: a routing run with two threads
// gives the same report, convergence times and final tables as with one, on floors
// small enough that a cell's rounds come round within a batch (the settle paths)
// and large enough that most recomputes run beside the events, with faults of
// every kind and changes of the floor while it runs.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cells/recompute_pipeline.hpp"
#include "core/topology.hpp"
#include "random_maps.hpp"
#include "sim/routing_report.hpp"
#include "sim/routing_run.hpp"
#include "worlds/grid_world.hpp"

namespace afada {
namespace {

struct Outcome {
  std::string report;  // the JSON report without its wall clock
  std::string tables;  // the final tables, as --dump-tables writes them
  std::uint64_t beside = 0;
  std::uint64_t here = 0;
};

Outcome run_with(const GridMap& map, RoutingRunConfig config, int threads) {
  config.network.routing_threads = threads;
  RoutingRun run(map, Topology(map).stats(), std::move(config));
  run.run();
  auto j = routing_report(run, {"m.map", true, 0.0});
  EXPECT_EQ(j["wall_clock"]["threads"], threads);
  j.erase("wall_clock");
  return {j.dump(), routing_tables_csv(run.network()), run.network().recomputes_beside(),
          run.network().recomputes_here()};
}

// Scripted changes of the floor at cells that exist on `map` (first found from the centre).
std::vector<ScriptedEvent> changes_of(const GridMap& map) {
  std::vector<Position> cells;
  for (int y = map.height() / 2; y < map.height() && cells.size() < 2; ++y) {
    for (int x = map.width() / 2; x < map.width() && cells.size() < 2; ++x) {
      if (map.has_cell({x, y})) cells.push_back({x, y});
    }
  }
  if (cells.size() < 2) return {};
  return validate_events(map,
                         {{ScriptedEvent::Kind::Crash, cells[0], 30.0},
                          {ScriptedEvent::Kind::Remove, cells[1], 30.0},
                          {ScriptedEvent::Kind::Recover, cells[0], 70.0},
                          {ScriptedEvent::Kind::Add, cells[1], 90.0}},
                         "test");
}

TEST(RecomputePipeline, TwoThreadsGiveTheSameRunAsOne) {
  struct Case {
    const char* name;
    GridMap map;
    ChannelParams channel;
    bool corrupt;
    RecoveryState recovery;
    bool events;
  };
  // clang-format off
  const std::vector<Case> cases = {
      // Floors of fewer cells than a hand-over's worth of rounds: a cell's next
      // round finds its last one still with the side thread, or queued.
      {"3x3, loss, changes", GridMap::open_grid(3, 3), {0.005, 0.0, 0.3, 0.1}, false, RecoveryState::Empty, true},
      {"4x4, loss, corrupt, changes", GridMap::open_grid(4, 4), {0.005, 0.2, 0.3, 0.1}, true, RecoveryState::Corrupt, true},
      {"5x5, clean", testing::random_map(1, 5, 5, 0.1, 0.1), {}, false, RecoveryState::Keep, false},
      {"6x6, faults, changes", testing::random_map(2, 6, 6, 0.1, 0.2), {0.01, 0.3, 0.1, 0.05}, true, RecoveryState::Corrupt, true},
      {"12x12, loss, changes", testing::random_map(3, 12, 12, 0.2, 0.1), {0.005, 0.0, 0.2, 0.0}, false, RecoveryState::Empty, true},
      {"33x33, jitter, corrupt, changes", testing::random_map(4, 33, 33, 0.15, 0.05), {0.005, 0.5, 0.05, 0.05}, true, RecoveryState::Keep, true},
      {"40x30 open", GridMap::open_grid(40, 30), {}, false, RecoveryState::Keep, false},
  };
  // clang-format on
  for (const Case& c : cases) {
    RoutingRunConfig config;
    config.network.seed = 7;
    config.network.channel = c.channel;
    config.network.corrupt_start = c.corrupt;
    config.network.recovery = c.recovery;
    if (c.events) config.events = changes_of(c.map);
    const Outcome one = run_with(c.map, config, 1);
    const Outcome two = run_with(c.map, config, 2);
    EXPECT_EQ(one.report, two.report) << c.name;
    EXPECT_EQ(one.tables, two.tables) << c.name;
    EXPECT_EQ(one.beside + one.here, 0U) << c.name;  // one thread: no pipeline at all
    // Two: every round through the pipeline (how many beside the events depends on
    // how the system schedules the threads, so nothing is asserted about that).
    EXPECT_GT(two.beside + two.here, 0U) << c.name;
  }
}

// What a monitor sees: every change, in order, with its time and the table as the
// change left it, over one long run_until (no hand-over forced by the caller), on
// floors so small that a cell's rounds come round before its last one is reported.
std::vector<std::string> changes_seen(const GridMap& map, const ChannelParams& channel, int threads) {
  EventQueue queue;
  CellNetworkParams p;
  p.seed = 11;
  p.channel = channel;
  p.routing_threads = threads;
  CellNetwork net(map, p, queue);
  std::vector<std::string> seen;
  std::vector<std::uint16_t> dist;
  std::vector<std::uint8_t> next;
  net.set_table_observer([&](CellId c, SimTime at) {
    net.cell(c)->routing().export_tables(dist, next);
    std::string row = fmt::format("{} {}:", c.value, at.count());
    for (std::size_t k = 0; k < dist.size(); ++k) row += fmt::format(" {}/{}", dist[k], next[k]);
    seen.push_back(std::move(row));
  });
  net.boot();
  net.run_until(from_seconds(300.0));
  return seen;
}

TEST(RecomputePipeline, MonitorsSeeTheSameChangesInTheSameOrder) {
  // From fewer cells than a hand-over's worth of rounds (16) to a few times that.
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{2, 2}, {3, 3}, {4, 4}, {4, 5}, {5, 5}, {4, 6}, {6, 6}}) {
    const GridMap map = GridMap::open_grid(w, h);
    const ChannelParams lossy{0.005, 0.3, 0.3, 0.1};  // tables lost and reordered: changes all along
    const auto one = changes_seen(map, lossy, 1);
    const auto two = changes_seen(map, lossy, 2);
    EXPECT_GT(one.size(), 10U) << w << "x" << h;
    EXPECT_EQ(one, two) << w << "x" << h;
  }
}

// The pipeline alone, against recomputing at once: a few cells whose rounds come
// round again and again within a batch, each recompute heavy (whole tables of
// garbage, so that the side thread is often busy while rounds queue here), hand-over
// sizes from 1 on. Whatever the threads' timing, every report comes in round order
// and finds the table as its round left it.
TEST(RecomputePipeline, ReportsEveryRoundInOrderWithItsTable) {
  constexpr std::uint32_t kKeys = 4096;
  constexpr std::size_t kCells = 4;
  constexpr std::size_t kRounds = 600;
  for (const std::size_t batch : {1, 2, 3, 8}) {
    for (const std::size_t min_hand_over : {1, 2, 5}) {
      Rng rng(batch * 10 + min_hand_over, StreamPurpose::CorruptState);
      TableWorkspace ws;
      // The rounds: which cell, and its inputs (fresh garbage each time, so most
      // recomputes change the table).
      std::vector<std::pair<std::size_t, PortInputs>> rounds;
      for (std::size_t r = 0; r < kRounds; ++r) {
        PortInputs in{};
        for (auto& port : in) {
          if (rng.below(4) != 0) port = RoutingTable::garbage_snapshot(kKeys, 100, ws, rng);
        }
        rounds.emplace_back(rng.below(kCells), in);
      }
      auto fresh_tables = [&] {
        std::vector<std::unique_ptr<RoutingTable>> t;
        for (std::uint32_t c = 0; c < kCells; ++c)
          t.push_back(std::make_unique<RoutingTable>(CellId{c}, kKeys, 100, ws));
        return t;
      };
      auto seen_row = [](const std::vector<std::unique_ptr<RoutingTable>>& t, CellId c, SimTime at) {
        std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the table's words
        for (RouteWord w : t[c.value]->published()->words) h = (h ^ w) * 1099511628211ULL;
        return fmt::format("{} {} {}", c.value, at.count(), h);
      };

      std::vector<std::string> expected;
      auto once = fresh_tables();
      for (std::size_t r = 0; r < kRounds; ++r) {
        const CellId c{static_cast<std::uint32_t>(rounds[r].first)};
        if (once[c.value]->recompute(rounds[r].second)) expected.push_back(seen_row(once, c, SimTime(r)));
      }

      std::vector<std::string> seen;
      auto piped = fresh_tables();
      RecomputePipeline pipe(
          kCells, batch, [&](CellId c, SimTime at) { seen.push_back(seen_row(piped, c, at)); }, min_hand_over);
      std::size_t r = 0;
      while (r < kRounds) {
        pipe.step([&] {
          for (; r < kRounds; ++r) {
            if (pipe.should_hand_over()) return;
            const CellId c{static_cast<std::uint32_t>(rounds[r].first)};
            pipe.settle(c);
            pipe.submit(c, *piped[c.value], rounds[r].second, SimTime(static_cast<std::int64_t>(r)));
          }
        });
      }
      pipe.drain();
      EXPECT_EQ(seen, expected) << "batch " << batch << ", hand-over from " << min_hand_over;
      EXPECT_EQ(pipe.side_jobs() + pipe.here_jobs(), kRounds);
    }
  }
}

// Vehicles read the tables at any time, and their world drives the queue itself:
// the pipeline is for routing runs only, and says so.
TEST(RecomputePipeline, RefusesAFloorWithVehicles) {
  const GridMap map = GridMap::open_grid(4, 4);
  EventQueue queue;
  CellNetworkParams p;
  p.routing_threads = 2;
  CellNetwork net(map, p, queue);
  GridWorld world(queue, {});
  EXPECT_THROW(net.attach_world(world), std::logic_error);
  p.routing_threads = 3;
  EXPECT_THROW(CellNetwork(map, p, queue), std::invalid_argument);
}

}  // namespace
}  // namespace afada
