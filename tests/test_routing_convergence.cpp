// Algorithm 1 on whole floors: convergence to BFS distances, the next-hop property,
// self-stabilization from corrupted state, topology changes (removal, crash,
// addition, partition and healing) and determinism.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <set>
#include <vector>

#include "core/hash.hpp"
#include "random_maps.hpp"
#include "routing_checks.hpp"
#include "sim/routing_report.hpp"

namespace afada {
namespace {

RoutingRun make_run(const GridMap& map, RoutingRunConfig config) {
  return RoutingRun(map, Topology(map).stats(), std::move(config));
}

// The paper's property, checked on the tables alone: next_i[g] = k implies
// dist_k[g] = dist_i[g] - 1, for every live cell i and destination g != i.
void expect_next_hop_property(const CellNetwork& net) {
  const GridMap& map = net.map();
  for (std::uint32_t i = 0; i < map.slot_count(); ++i) {
    if (!net.is_live(CellId{i})) continue;
    const RoutingTable& t = net.cell(CellId{i})->routing();
    for (std::uint32_t g = 0; g < map.slot_count(); ++g) {
      if (g == i || t.dist(CellId{g}) == kNoRoute) continue;
      const std::uint8_t port = t.next(CellId{g});
      ASSERT_LT(port, kPortCount);
      const Position k = step(map.position_of(CellId{i}), static_cast<Direction>(port));
      ASSERT_TRUE(net.is_live(map.id_of(k)));
      ASSERT_EQ(net.cell(map.id_of(k))->routing().dist(CellId{g}), t.dist(CellId{g}) - 1)
          << "next" << to_string(map.position_of(CellId{i})) << "[" << to_string(map.position_of(CellId{g})) << "]";
    }
  }
}

using testing::wrong_cells_by_full_check;

void expect_converged(const RoutingRun& run, const std::string& what) {
  for (const EventOutcome& o : run.outcomes()) {
    EXPECT_TRUE(o.converged_after_s.has_value()) << what << ": " << o.kind << " at t=" << o.t_s;
  }
  EXPECT_TRUE(run.tracker().converged()) << what << ": " << run.tracker().first_error().value_or("");
  EXPECT_EQ(wrong_cells_by_full_check(run.network()), 0U) << what;
  expect_next_hop_property(run.network());
}

TEST(RoutingConvergence, OpenGridConvergesFromEmpty) {
  const GridMap map = GridMap::open_grid(8, 8);
  RoutingRun run = make_run(map, {});
  run.run();
  expect_converged(run, "open 8x8");
  // Information travels at most one hop per round, so no faster than the diameter.
  EXPECT_GE(*run.outcomes()[0].converged_after_s, 14 * 2.0 * 0.5);
  EXPECT_EQ(run.network().cell(map.id_of({0, 0}))->routing().dist(map.id_of({7, 7})), 14);
}

TEST(RoutingConvergence, RandomMapsWithOneWayCellsConverge) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed, StreamPurpose::Test);
    const GridMap map =
        testing::random_map(seed, 4 + static_cast<int>(rng.below(12)), 4 + static_cast<int>(rng.below(12)),
                            0.25 * rng.uniform01(), 0.3 * rng.uniform01());
    RoutingRunConfig c;
    c.network.seed = seed;
    RoutingRun run = make_run(map, c);
    run.run();
    expect_converged(run, map.name());
  }
}

TEST(RoutingConvergence, ConvergesDespiteLossDuplicationAndReordering) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const GridMap map = testing::random_map(100 + seed, 10, 10, 0.2, 0.1);
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.channel = {0.01, 1.5, 0.3 * static_cast<double>(seed % 4) / 3.0, 0.1};
    RoutingRun run = make_run(map, c);
    run.run();
    expect_converged(run, map.name() + " with faults");
    EXPECT_GT(run.network().channel().total().duplicated, 0U);
  }
}

// The paper's heartbeat settings (3 s period, 10 s timeout) assume a reliable link:
// when about three heartbeats and routing tables in a row are lost, a live
// neighbour is dropped and the tables go wrong for a while. The report must show
// it, and a reliable channel must never relapse.
TEST(RoutingConvergence, RelapsesUnderHeavyLossAreReported) {
  const GridMap map = testing::random_map(9, 16, 16, 0.1, 0.0);
  auto relapses = [&](double loss) {
    RoutingRunConfig c;
    c.network.channel.loss = loss;
    c.until_s = 3000.0;
    RoutingRun run = make_run(map, c);
    run.run();
    const EventOutcome& start = run.outcomes()[0];
    EXPECT_TRUE(start.first_converged_after_s.has_value());
    if (start.relapses == 0) {
      EXPECT_EQ(start.wrong_after_first_s, 0.0);
    }
    return start;
  };
  const EventOutcome reliable = relapses(0.0);
  EXPECT_EQ(reliable.relapses, 0U);
  EXPECT_EQ(reliable.converged_after_s, reliable.first_converged_after_s);
  const EventOutcome lossy = relapses(0.35);
  EXPECT_GT(lossy.relapses, 0U);
  EXPECT_GT(lossy.wrong_after_first_s, 0.0);
}

TEST(RoutingConvergence, ShippedMovingAiMapsConverge) {
  for (const char* name : {"random-32-32-10", "room-32-32-4", "maze-32-32-2", "den312d"}) {
    const GridMap map =
        GridMap::read(std::filesystem::path(AFADA_SOURCE_DIR) / "networks" / (std::string(name) + ".map"));
    RoutingRun run = make_run(map, {});
    run.run();
    expect_converged(run, name);
  }
}

TEST(RoutingConvergence, SelfStabilizesFromCorruptedState) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const GridMap map = testing::random_map(200 + seed, 12, 9, 0.2, 0.1);
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.corrupt_start = true;
    c.network.channel.loss = 0.1;
    RoutingRun run = make_run(map, c);
    run.run();
    expect_converged(run, map.name() + " corrupted");
    // Entries for ids that hold no cell (garbage at the start) are all gone.
    for (std::uint32_t i = 0; i < map.slot_count(); ++i) {
      if (!run.network().is_live(CellId{i})) continue;
      for (std::uint32_t k = 0; k < map.slot_count(); ++k) {
        if (!map.has_cell(map.position_of(CellId{k}))) {
          EXPECT_EQ(run.network().cell(CellId{i})->routing().dist(CellId{k}), kNoRoute);
        }
      }
    }
  }
}

using testing::Floor;

TEST(RoutingConvergence, TrackerAgreesWithAFullCheckThroughoutFaultyRuns) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const GridMap map = testing::random_map(300 + seed, 9, 9, 0.2, 0.15);
    CellNetworkParams p;
    p.seed = seed;
    p.corrupt_start = seed % 2 == 0;
    p.channel = {0.01, 0.8, 0.25, 0.1};
    p.recovery = seed % 3 == 0 ? RecoveryState::Corrupt : RecoveryState::Empty;
    Floor f(map, p);
    Position victim{4, 4};
    while (!map.has_cell(victim)) ++victim.x;
    for (int t = 1; t <= 500; ++t) {
      f.run_to(3.0 * t);
      if (t == 60) f.net.crash_cell(victim);
      if (t == 120) f.net.recover_cell(victim);
      if (t == 60 || t == 120) f.tracker.topology_changed();
      ASSERT_EQ(f.tracker.wrong_cells(), wrong_cells_by_full_check(f.net)) << "seed " << seed << " t " << 3 * t;
    }
    EXPECT_TRUE(f.tracker.converged()) << "seed " << seed;
  }
}

TEST(RoutingConvergence, ACrashIsNoticedWithinTheHeartbeatTimeout) {
  Floor f(GridMap::open_grid(5, 5));
  f.run_to(100);
  ASSERT_TRUE(f.tracker.converged());
  f.net.crash_cell({2, 2});
  f.tracker.topology_changed();
  EXPECT_TRUE(f.detector({2, 1}).is_up(Direction::South));
  f.run_to(100 + 10.0 + 0.01);  // last heartbeat heard at or before the crash
  for (auto [p, d] : {std::pair{Position{2, 1}, Direction::South},
                      {Position{1, 2}, Direction::East},
                      {Position{3, 2}, Direction::West},
                      {Position{2, 3}, Direction::North}}) {
    EXPECT_FALSE(f.detector(p).is_up(d)) << to_string(p);
  }
}

TEST(RoutingConvergence, ARemovalIsNoticedAtOnce) {
  Floor f(GridMap::open_grid(5, 5));
  f.run_to(50);
  f.net.remove_cell({2, 2});
  EXPECT_FALSE(f.detector({2, 1}).is_up(Direction::South));
  EXPECT_FALSE(f.detector({2, 1}).is_physical(Direction::South));
}

// Summed over every kind of message the cells exchange.
MessageCounts all_counts(const CellNetwork& net) {
  MessageCounts all;
  for (std::size_t k = 0; k < kMessageKindCount; ++k) all += net.counts(static_cast<MessageKind>(k));
  return all;
}

// A crashed cell neither sends nor receives: on a floor of two cells, once what it
// sent before the crash has landed, the live one goes on sending, nothing is
// delivered anywhere, and what the live one sends arrives undeliverable (all of it
// once the live one is stopped too; at most a heartbeat and a table of it may have
// been in flight when counting began). After the recovery both hear each other.
TEST(RoutingConvergence, ACrashedCellNeitherSendsNorReceives) {
  Floor f(GridMap::open_grid(2, 1));  // a lossless channel without duplicates: every message arrives
  f.run_to(30);
  f.net.crash_cell({1, 0});
  f.run_to(31);  // the latency is 5 ms
  const MessageCounts before = all_counts(f.net);
  f.run_to(91);
  const MessageCounts during = all_counts(f.net);
  EXPECT_EQ(during.delivered, before.delivered);
  // The live cell's heartbeats every 3 s go on (they are how it would hear the other
  // again); its tables only until the other times out.
  EXPECT_GE(during.sent - before.sent, 20U);
  f.net.crash_cell({0, 0});
  f.run_to(92);
  const MessageCounts quiet = all_counts(f.net);
  EXPECT_EQ(quiet.sent, during.sent);
  EXPECT_EQ(quiet.delivered, before.delivered);
  EXPECT_GE(quiet.undeliverable - before.undeliverable, quiet.sent - before.sent);
  EXPECT_LE(quiet.undeliverable - before.undeliverable, quiet.sent - before.sent + 2);
  f.net.recover_cell({0, 0});
  f.net.recover_cell({1, 0});
  f.run_to(102);
  const MessageCounts after = all_counts(f.net);
  EXPECT_GT(after.delivered, quiet.delivered);
  EXPECT_TRUE(f.detector({0, 0}).is_up(Direction::East));
  EXPECT_TRUE(f.detector({1, 0}).is_up(Direction::West));
}

// Cells are not in lock-step: each one's rounds keep a phase of its own, drawn from
// the seed. On an empty start a cell's first round changes its table (dist[i] = 0),
// so the first change of each table tells its phase.
TEST(RoutingConvergence, EachCellRoundsAtAPhaseOfItsOwnFromTheSeed) {
  const auto first_rounds = [](std::uint64_t seed) {
    CellNetworkParams p;
    p.seed = seed;
    const GridMap map = GridMap::open_grid(8, 8);
    EventQueue queue;
    CellNetwork net(map, p, queue);
    std::vector<std::optional<double>> first(map.slot_count());
    net.set_table_observer([&first](CellId c, SimTime at) {
      if (!first[c.value]) first[c.value] = to_seconds(at);
    });
    net.boot();
    queue.run_until(from_seconds(p.routing_period_s));
    return first;
  };
  const auto a = first_rounds(1);
  std::set<double> phases;
  std::size_t early = 0;
  for (const auto& t : a) {
    ASSERT_TRUE(t.has_value());  // every cell made its first round within one period
    EXPECT_GE(*t, 0.0);
    EXPECT_LT(*t, CellNetworkParams{}.routing_period_s);
    phases.insert(*t);
    early += *t < 1.0;
  }
  EXPECT_GE(phases.size(), 60U);  // of 64 cells (simulated time is in nanoseconds)
  EXPECT_GE(early, 16U);          // spread over the period, not bunched
  EXPECT_LE(early, 48U);
  EXPECT_EQ(first_rounds(1), a);
  EXPECT_NE(first_rounds(2), a);
}

TEST(RoutingConvergence, UnreachableEntriesDisappearWithinTheDBound) {
  // A dead-end corridor: crashing (1,0) cuts (0,0) off, and every other cell's entry
  // for (0,0) must count up to D and vanish.
  const GridMap map = GridMap::parse("type octile\nheight 1\nwidth 12\nmap\n............\n", "corridor");
  RoutingRunConfig c;
  c.events = validate_events(map, {{ScriptedEvent::Kind::Crash, {1, 0}, 60.0}}, "test");
  RoutingRun run = make_run(map, c);
  run.run();
  expect_converged(run, "corridor crash");
  const double bound = c.network.heartbeat_timeout_s + 3.0 * run.network().max_diameter() * c.network.routing_period_s;
  EXPECT_LE(*run.outcomes()[1].converged_after_s, bound);
  for (int x = 2; x < 12; ++x) {
    EXPECT_EQ(run.network().cell(map.id_of({x, 0}))->routing().dist(map.id_of({0, 0})), kNoRoute);
  }
}

TEST(RoutingConvergence, AnAddedCellAppearsEverywhereReachable) {
  const GridMap map = GridMap::parse("type octile\nheight 3\nwidth 5\nmap\n.....\n.@@@.\n.....\n", "ring");
  RoutingRunConfig c;
  c.events = validate_events(map, {{ScriptedEvent::Kind::Add, {2, 1}, 80.0}}, "test");
  RoutingRun run = make_run(map, c);
  run.run();
  expect_converged(run, "ring add");
  const CellId added = map.id_of({2, 1});
  for (std::uint32_t i = 0; i < map.slot_count(); ++i) {
    if (!run.network().is_live(CellId{i})) continue;
    EXPECT_NE(run.network().cell(CellId{i})->routing().dist(added), kNoRoute);
  }
  // The shortcut through the new cell is used: (2,0) -> (2,2) is now 2 hops.
  EXPECT_EQ(run.network().cell(map.id_of({2, 0}))->routing().dist(map.id_of({2, 2})), 2);
}

TEST(RoutingConvergence, APartitionAndItsHealing) {
  const GridMap map = GridMap::parse("type octile\nheight 2\nwidth 9\nmap\n.........\n.........\n", "band");
  RoutingRunConfig c;
  c.events = validate_events(map,
                             {{ScriptedEvent::Kind::Remove, {4, 0}, 60.0},
                              {ScriptedEvent::Kind::Crash, {4, 1}, 60.0},
                              {ScriptedEvent::Kind::Add, {4, 0}, 300.0},
                              {ScriptedEvent::Kind::Recover, {4, 1}, 300.0}},
                             "test");
  c.until_s = 299.0;
  {
    RoutingRun split = make_run(map, c);
    split.run();
    expect_converged(split, "partitioned");
    EXPECT_EQ(split.network().cell(map.id_of({0, 0}))->routing().dist(map.id_of({8, 0})), kNoRoute);
    EXPECT_EQ(split.network().cell(map.id_of({0, 0}))->routing().dist(map.id_of({3, 1})), 4);
  }
  c.until_s.reset();
  RoutingRun healed = make_run(map, c);
  healed.run();
  expect_converged(healed, "healed");
  EXPECT_EQ(healed.network().cell(map.id_of({0, 0}))->routing().dist(map.id_of({8, 0})), 8);
}

TEST(RoutingConvergence, RecoveryFromEveryKindOfKeptState) {
  const GridMap map = testing::random_map(77, 9, 9, 0.15, 0.0);
  Position victim{0, 0};
  while (!map.has_cell(victim)) ++victim.x;
  for (RecoveryState r : {RecoveryState::Keep, RecoveryState::Empty, RecoveryState::Corrupt}) {
    RoutingRunConfig c;
    c.network.recovery = r;
    c.events = validate_events(
        map, {{ScriptedEvent::Kind::Crash, victim, 50.0}, {ScriptedEvent::Kind::Recover, victim, 70.0}}, "test");
    RoutingRun run = make_run(map, c);
    run.run();
    EXPECT_TRUE(run.outcomes().back().converged_after_s.has_value());
    EXPECT_TRUE(run.tracker().converged());
  }
}

std::string report_without_wall_clock(const RoutingRun& run) {
  auto j = routing_report(run, {"m.map", true, 0.0});
  j.erase("wall_clock");
  return j.dump();
}

TEST(RoutingConvergence, SameSeedSameBytesOtherSeedOtherRun) {
  const GridMap map = testing::random_map(5, 10, 10, 0.2, 0.1);
  auto run_with = [&](std::uint64_t seed) {
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.channel = {0.01, 0.3, 0.1, 0.05};
    c.network.corrupt_start = true;
    if (map.has_cell({5, 5})) c.events = validate_events(map, {{ScriptedEvent::Kind::Crash, {5, 5}, 40.0}}, "test");
    RoutingRun run = make_run(map, c);
    run.run();
    return std::pair{report_without_wall_clock(run), routing_tables_csv(run.network())};
  };
  const auto a = run_with(3);
  const auto b = run_with(3);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, run_with(4).first);
}

// Golden hash: a fixed scenario's full JSON report (without wall clock). If a change
// alters behaviour on purpose, update the constant and say why in the commit.
TEST(RoutingConvergence, GoldenDeterminismHash) {
  const GridMap map = testing::random_map(42, 12, 12, 0.2, 0.1);
  RoutingRunConfig c;
  c.network.seed = 42;
  c.network.channel = {0.01, 0.5, 0.15, 0.05};
  c.network.corrupt_start = true;
  RoutingRun run = make_run(map, c);
  run.run();
  const std::string text = report_without_wall_clock(run) + routing_tables_csv(run.network());
  EXPECT_EQ(fnv1a64(text), 5296927028814124508ULL) << "golden hash";
}

}  // namespace
}  // namespace afada
