// Destination-restricted tables (docs/routing.md): Algorithm 1 over a set of keys
// converges to the BFS distances to those keys, through faults and topology changes;
// every key's entries are those the full tables have at the same instant; vehicles
// guided by restricted tables make the same moves; the scenario key and the
// command-line option, with the memory estimate they change.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "core/topology.hpp"
#include "random_maps.hpp"
#include "routing_checks.hpp"
#include "sim/routing_report.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"

namespace afada {
namespace {

RoutingRun make_run(const GridMap& map, RoutingRunConfig config) {
  return RoutingRun(map, Topology(map).stats(), std::move(config));
}

using testing::wrong_cells_by_full_check;

// A random cell of the map at least one step from the border, for events.
Position inner_cell(const GridMap& map, Rng& rng) {
  for (;;) {
    const Position p{static_cast<int>(1 + rng.below(static_cast<std::uint64_t>(map.width() - 2))),
                     static_cast<int>(1 + rng.below(static_cast<std::uint64_t>(map.height() - 2)))};
    if (map.has_cell(p)) return p;
  }
}

TEST(RoutingDestinations, RestrictedTablesConvergeToBfsThroughFaultsAndChanges) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const GridMap map = testing::random_map(seed, 14, 11, 0.2, 0.1);
    Rng rng(seed, StreamPurpose::Test);
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.destinations = random_destinations(map, 1 + seed, seed);
    if (seed % 2 == 0) c.network.channel = {0.005, 0.3, 0.1, 0.05};  // loss, duplication, reordering
    c.network.corrupt_start = seed % 3 == 0;
    c.network.recovery = seed % 3 == 0 ? RecoveryState::Corrupt : seed % 3 == 1 ? RecoveryState::Empty
                                                                                 : RecoveryState::Keep;
    // A destination itself among the cells that crash or go.
    const Position key = map.position_of((*c.network.destinations)[0]);
    const Position other = inner_cell(map, rng);
    c.events = validate_events(map,
                               {{ScriptedEvent::Kind::Crash, key, 300.0, 0},
                                {ScriptedEvent::Kind::Recover, key, 700.0, 0},
                                {ScriptedEvent::Kind::Remove, other == key ? Position{0, 0} : other, 1100.0, 0}},
                               "test");
    RoutingRun run = make_run(map, c);
    run.run();
    const std::string what = "seed " + std::to_string(seed);
    for (const EventOutcome& o : run.outcomes()) {
      EXPECT_TRUE(o.converged_after_s.has_value()) << what << ": " << o.kind << " at t=" << o.t_s;
    }
    EXPECT_TRUE(run.tracker().converged()) << what << ": " << run.tracker().first_error().value_or("");
    EXPECT_EQ(wrong_cells_by_full_check(run.network()), 0U) << what;
    // Nothing but the keys anywhere.
    const CellNetwork& net = run.network();
    EXPECT_EQ(net.route_keys().size(), c.network.destinations->size());
    for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
      if (!net.is_live(CellId{v})) continue;
      EXPECT_EQ(net.cell(CellId{v})->routing().key_count(), net.route_keys().size());
      for (std::uint32_t k = 0; k < map.slot_count(); ++k) {
        if (!net.cell(CellId{v})->routing().published()->words.empty() &&
            std::find(net.route_keys().begin(), net.route_keys().end(), k) == net.route_keys().end()) {
          ASSERT_EQ(net.cell(CellId{v})->routing().dist(CellId{k}), kNoRoute) << what;
        }
      }
    }
  }
}

// Algorithm 1 treats every key on its own, and no message's fate depends on its
// size: with the same seed, events and D, every key's dist and next are those of
// the full tables, cell by cell, at every instant compared.
TEST(RoutingDestinations, EveryKeysEntriesAreThoseOfTheFullTables) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const GridMap map = testing::random_map(seed + 20, 12, 10, 0.15, 0.1);
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.max_diameter = default_max_diameter(Topology(map).diameter());
    c.network.channel = {0.005, 0.2, 0.1, 0.02};
    Rng rng(seed, StreamPurpose::Test);
    const Position a = inner_cell(map, rng);
    c.events = validate_events(map, {{ScriptedEvent::Kind::Crash, a, 100.0, 0}, {ScriptedEvent::Kind::Recover, a, 250.0, 0}},
                               "test");
    c.until_s = 400.0;
    RoutingRunConfig r = c;
    r.network.destinations = random_destinations(map, 5, seed);
    RoutingRun full = make_run(map, c);
    RoutingRun restricted = make_run(map, r);
    full.run();
    restricted.run();
    for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
      if (!full.network().is_live(CellId{v})) continue;
      const RoutingTable& f = full.network().cell(CellId{v})->routing();
      const RoutingTable& t = restricted.network().cell(CellId{v})->routing();
      for (const CellId k : *r.network.destinations) {
        ASSERT_EQ(t.dist(k), f.dist(k)) << "seed " << seed << " cell " << v << " key " << k.value;
        ASSERT_EQ(t.next(k), f.next(k)) << "seed " << seed << " cell " << v << " key " << k.value;
      }
    }
    // The keys' entries are some of the full tables': correct for good no later.
    ASSERT_EQ(full.outcomes().size(), restricted.outcomes().size());
    for (std::size_t i = 0; i < full.outcomes().size(); ++i) {
      if (!full.outcomes()[i].converged_after_s) continue;
      ASSERT_TRUE(restricted.outcomes()[i].converged_after_s.has_value()) << "seed " << seed;
      EXPECT_LE(*restricted.outcomes()[i].converged_after_s, *full.outcomes()[i].converged_after_s);
    }
  }
}

TEST(RoutingDestinations, OnlyKeysAdvertiseThemselvesAndTheRestRelay) {
  const GridMap map = GridMap::open_grid(6, 1);
  RoutingRunConfig c;
  c.network.destinations = std::vector<CellId>{map.id_of({5, 0})};
  RoutingRun run = make_run(map, c);
  run.run();
  const CellNetwork& net = run.network();
  EXPECT_EQ(net.cell(map.id_of({0, 0}))->routing().dist(map.id_of({5, 0})), 5);
  EXPECT_EQ(net.cell(map.id_of({0, 0}))->routing().next(map.id_of({5, 0})), index(Direction::East));
  EXPECT_EQ(net.cell(map.id_of({5, 0}))->routing().next(map.id_of({5, 0})), kNextSelf);
  EXPECT_EQ(net.cell(map.id_of({5, 0}))->routing().dist(map.id_of({0, 0})), kNoRoute);  // no key: no route
  EXPECT_EQ(net.cell(map.id_of({2, 0}))->routing().published()->present, 1U);
  // D from the longest route to the key (5), not the map's diameter.
  EXPECT_EQ(net.max_diameter(), default_max_diameter(5));
  // An added cell that is a key advertises itself from then on.
  const GridMap gap = GridMap::parse("type afada\nheight 1\nwidth 5\nmap\n..@..\n", "gap");
  RoutingRunConfig g;
  g.network.destinations = std::vector<CellId>{gap.id_of({2, 0})};
  g.network.max_diameter = 10;
  g.events = validate_events(gap, {{ScriptedEvent::Kind::Add, {2, 0}, 50.0, 0}}, "test");
  RoutingRun added = make_run(gap, g);
  added.run();
  EXPECT_TRUE(added.tracker().converged());
  EXPECT_EQ(added.network().cell(gap.id_of({0, 0}))->routing().dist(gap.id_of({2, 0})), 2);
}

std::string read_text(const std::filesystem::path& f) { return testing::slurp(f); }

// A shipped scenario with `extra` keys (replacing `replace` by `with` first).
Scenario shipped(const std::string& name, const std::string& extra, const std::string& replace = "",
                 const std::string& with = "") {
  const std::filesystem::path file = std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios" / name;
  std::string text = read_text(file);
  if (!replace.empty()) text.replace(text.find(replace), replace.size(), with);
  Scenario s = parse_scenario(text + extra, file.string(), file.parent_path());
  s.backend = "grid";
  return s;
}

// Where the warm-up is fixed (converged tables would end it sooner) and D is the
// same, the vehicles read the same entries at the same instants: the same moves.
TEST(RoutingDestinations, VehiclesMakeTheSameMovesWithRestrictedTables) {
  struct Case {
    const char* file;
    const char* replace;
    const char* with;
  };
  for (const Case& k : {Case{"mapf-room-32-32-4.yaml", "", ""},
                        Case{"dynamic-round-trips.yaml", "", ""},
                        Case{"parking-comb-48.yaml", "duration_s: 5400", "duration_s: 1800"},
                        Case{"lossy-multistep.yaml", "", ""}}) {
    const Scenario probe = shipped(k.file, "", k.replace, k.with);
    const int d = default_max_diameter(Topology(probe.map).diameter());
    const bool has_routing = read_text(std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios" / k.file)
                                 .find("\nrouting:") != std::string::npos;
    ASSERT_FALSE(has_routing) << k.file;
    auto run = [&](const char* which) {
      TrafficRun r(shipped(k.file,
                           fmt::format("\nwarmup_s: 300\nrouting: {{max_diameter: {}, destinations: {}}}\n", d, which),
                           k.replace, k.with));
      r.run();
      return std::pair{r.moves(), r.all_done()};
    };
    TrafficRun used(shipped(k.file, fmt::format("\nwarmup_s: 300\nrouting: {{max_diameter: {}, destinations: used}}\n", d),
                            k.replace, k.with));
    used.run();
    EXPECT_EQ(used.safety().collisions(), 0U) << k.file;
    EXPECT_TRUE(used.network().restricted());
    EXPECT_LT(used.network().route_keys().size(), probe.map.cell_count());
    const auto [all, all_done] = run("all");
    const std::vector<MoveRecord>& mine = used.moves();
    EXPECT_GT(all.size(), 20U) << k.file;
    EXPECT_EQ(used.all_done(), all_done) << k.file;
    ASSERT_EQ(all.size(), mine.size()) << k.file;
    for (std::size_t i = 0; i < all.size(); ++i) {
      ASSERT_EQ(all[i].vehicle, mine[i].vehicle) << k.file << " move " << i;
      ASSERT_EQ(all[i].t_depart_s, mine[i].t_depart_s) << k.file << " move " << i;
      ASSERT_EQ(all[i].t_arrive_s, mine[i].t_arrive_s) << k.file << " move " << i;
      ASSERT_EQ(all[i].from, mine[i].from) << k.file << " move " << i;
      ASSERT_EQ(all[i].to, mine[i].to) << k.file << " move " << i;
    }
  }
}

TEST(RoutingDestinations, TheScenarioKeyRoutesToWhatTheVehiclesUse) {
  const Scenario s = shipped("parking-comb-48.yaml", "routing: {destinations: used}\n");
  ASSERT_TRUE(s.network.destinations.has_value());
  std::set<std::uint32_t> want;
  for (std::uint32_t v = 0; v < s.map.slot_count(); ++v) {
    const Position p = s.map.position_of(CellId{v});
    if (s.map.has_cell(p) && (s.map.at(p).kind == CellKind::Bay || s.map.at(p).exit)) want.insert(v);
  }
  std::set<std::uint32_t> got;
  for (const CellId k : *s.network.destinations) got.insert(k.value);
  EXPECT_EQ(got, want);
  // Without parking, the destinations alone.
  const Scenario m = shipped("mapf-room-32-32-4.yaml", "routing: {destinations: used}\n");
  EXPECT_EQ(m.network.destinations->size(), 20U);
  EXPECT_FALSE(shipped("mapf-room-32-32-4.yaml", "routing: {destinations: all}\n").network.destinations);
  EXPECT_FALSE(shipped("mapf-room-32-32-4.yaml", "").network.destinations);
}

TEST(RoutingDestinations, TheScenarioKeyIsCheckedWithItsLine) {
  const std::filesystem::path dir = std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios";
  const std::string base = "map: ../networks/room-32-32-4.map\nvehicles:\n  - {start: [1, 1], destinations: [[3, 1]]}\n";
  try {
    parse_scenario(base + "routing:\n  destinations: some\n", "s.yaml", dir);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:5: destinations: 'some' is not one of: all, used"), std::string::npos)
        << e.what();
  }
  // D is held to the longest route to a destination, not to the map's diameter.
  try {
    parse_scenario(base + "routing: {destinations: used, max_diameter: 2}\n", "s.yaml", dir);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:4: routing: max_diameter 2 must exceed the longest route to a "
                                         "destination"),
              std::string::npos)
        << e.what();
  }
}

// The memory estimate counts the keys: a map whose full tables are refused runs
// with its destinations only, and the refusal of the full tables says so.
TEST(RoutingDestinations, TheMemoryEstimateCountsTheDestinations) {
  const GridMap map = GridMap::read(std::filesystem::path(AFADA_SOURCE_DIR) / "networks" / "den312d.map");
  // One destination more: one word more in each of 4.5 tables a cell.
  EXPECT_DOUBLE_EQ(routing_memory_estimate(map, 9) - routing_memory_estimate(map, 8),
                   static_cast<double>(map.cell_count()) * 2 * 4.5);
  EXPECT_LT(routing_memory_estimate(map, 9), routing_memory_estimate(map) / 10);
  MemoryLimit limit;
  limit.bytes = 20'000'000;
  limit.given = true;
  const std::filesystem::path dir = std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios";
  const std::string cells = "map: ../networks/den312d.map\nvehicles:\n  - {start: [20, 9], destinations: [[22, 9]]}\n";
  try {
    parse_scenario(cells, "s.yaml", dir, limit);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("routes to only the destinations used need less"), std::string::npos)
        << e.what();
  }
  const Scenario s = parse_scenario(cells + "routing: {destinations: used}\n", "s.yaml", dir, limit);
  EXPECT_EQ(s.network.destinations->size(), 1U);
  limit.bytes = 1000;
  try {
    parse_scenario(cells + "routing: {destinations: used}\n", "s.yaml", dir, limit);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:4: routing: destinations: used: 2445 cells routing to 1 destinations"),
              std::string::npos)
        << e.what();
  }
}

class RoutingDestinationsCli : public testing::CliTest {};

TEST_F(RoutingDestinationsCli, TheCommandLineRoutesToNDestinations) {
  const std::string map = std::string(AFADA_SOURCE_DIR) + "/networks/random-32-32-10.map";
  const testing::CliResult r = afada("routing " + map + " --destinations 12 --crash 16,16@300");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("routes to 12 destinations only"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tables correct"), std::string::npos) << r.out;
  const testing::CliResult bad = afada("routing " + map + " --destinations 0");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--destinations 0: expected all or a whole number of cells from 1 to the map's 922"),
            std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace afada
