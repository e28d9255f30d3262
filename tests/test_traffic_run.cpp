// Vehicles guided by cells, end to end on the grid world: property tests over
// random maps and faults, a protocol broken on purpose, a head-on deadlock, the
// paper's reconfigurable-environment demo, and the shared failure process.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>

#include "core/input_error.hpp"
#include "core/topology.hpp"
#include "random_maps.hpp"
#include "sim/traffic_report.hpp"
#include "sim/traffic_run.hpp"
#include "timeline.hpp"

namespace afada {
namespace {

Scenario base_scenario(GridMap map, std::uint64_t seed) {
  Scenario s;
  s.source = "test";
  s.name = "test";
  s.map = std::move(map);
  s.seed = seed;
  s.duration_s = 600.0;
  return s;
}

// `n` vehicles with distinct starts and distinct goals, all in one connected part.
void add_random_vehicles(Scenario& s, std::size_t n, Rng& rng) {
  const Topology topo(s.map);
  std::vector<Position> cells;
  for (std::uint32_t v = 0; v < s.map.slot_count(); ++v) {
    if (s.map.has_cell(s.map.position_of(CellId{v}))) cells.push_back(s.map.position_of(CellId{v}));
  }
  ASSERT_FALSE(cells.empty());
  // The part reachable from a random cell; retry until it is big enough.
  std::vector<Position> part;
  for (int tries = 0; tries < 50 && part.size() < 2 * n + 4; ++tries) {
    const Position root = cells[rng.below(cells.size())];
    const auto d = topo.distances_from(s.map.id_of(root));
    part.clear();
    for (Position p : cells) {
      if (d[s.map.id_of(p).value] >= 0) part.push_back(p);
    }
  }
  ASSERT_GE(part.size(), 2 * n + 4);
  auto draw = [&](std::set<Position>& used) {
    for (;;) {
      const Position p = part[rng.below(part.size())];
      if (used.insert(p).second) return p;
    }
  };
  std::set<Position> starts, goals;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleSpec v;
    v.name = fmt::format("v{}", i);  // not "v" + to_string(i): GCC 12's -Wrestrict misfires on it at -O3
    v.start = draw(starts);
    v.destinations = {draw(goals)};
    s.vehicles.push_back(v);
  }
}

struct FaultCase {
  double loss;
  double duplication;
  double jitter_s;
  int horizon;
};

// Zero collisions and illegal moves always, by both the safety monitor and the
// rebuilt timeline; every vehicle done, or the monitors report why not (a
// deadlock cycle, a stall, or a vehicle going round without progress).
TEST(TrafficRun, PropertyRandomMapsAndFaults) {
  const std::vector<FaultCase> cases{{0.0, 0.0, 0.0, 1},   {0.0, 0.0, 0.0, 4},  {0.1, 0.05, 0.02, 1},
                                     {0.1, 0.05, 0.02, 4}, {0.3, 0.1, 0.05, 1}, {0.3, 0.1, 0.05, 4}};
  int runs = 0, all_done = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    for (const FaultCase& f : cases) {
      Rng rng(seed, StreamPurpose::Test);
      // Two-way maps: every part is strongly connected, so every instance is solvable in principle.
      Scenario s = base_scenario(testing::random_map(seed, 9, 9, 0.12, 0.0), seed);
      s.network.channel = {0.005, f.jitter_s, f.loss, f.duplication};
      s.network.vehicle_link = {0.005, f.jitter_s, f.loss, f.duplication};
      s.network.reservation.horizon = f.horizon;
      add_random_vehicles(s, 2 + seed % 7, rng);
      if (HasFatalFailure()) return;
      s.duration_s = 1800.0;  // at 30% loss a crowded instance takes a while
      finalize_scenario(s);
      TrafficRun run(s);
      run.run();
      const std::string what =
          "seed " + std::to_string(seed) + " loss " + std::to_string(f.loss) + " horizon " + std::to_string(f.horizon);
      EXPECT_EQ(run.safety().collisions(), 0U) << what;
      EXPECT_EQ(run.safety().illegal_moves(), 0U) << what;
      EXPECT_EQ(testing::overlaps_from_moves(run.moves()), 0U) << what;
      const auto outcomes = run.outcomes();
      const bool explained = run.all_done() || !run.deadlocks().deadlocks().empty() ||
                             run.deadlocks().stalls().vehicles > 0 ||
                             std::any_of(outcomes.begin(), outcomes.end(), [](const auto& o) { return o.no_progress; });
      EXPECT_TRUE(explained) << what << ": not done, and no deadlock or stall reported";
      ++runs;
      all_done += run.all_done() ? 1 : 0;
    }
  }
  // Most instances finish: the reservation protocol is not merely safe by standing still.
  EXPECT_GE(all_done * 10, runs * 9) << all_done << " of " << runs << " runs finished";
}

// A cell that grants every request (a broken protocol) lets vehicles collide, and
// the safety monitor, which never reads the reservations, sees it.
TEST(TrafficRun, BrokenReservationIsCaughtBySafetyMonitor) {
  Scenario s = base_scenario(GridMap::open_grid(5, 5), 3);
  s.network.reservation.grant_always = true;
  // Four vehicles through the centre from all sides.
  s.vehicles = {{"n", {2, 0}, {{2, 4}}, false, 0.0, false, false, 0.0, 0},
                {"s", {2, 4}, {{2, 0}}, false, 0.0, false, false, 0.0, 0},
                {"w", {0, 2}, {{4, 2}}, false, 0.0, false, false, 0.0, 0},
                {"e", {4, 2}, {{0, 2}}, false, 0.0, false, false, 0.0, 0}};
  s.duration_s = 60.0;
  finalize_scenario(s);
  TrafficRun run(s);
  run.run();
  EXPECT_GT(run.safety().collisions(), 0U);
  EXPECT_GT(testing::overlaps_from_moves(run.moves()), 0U);
  // The same scenario with the real protocol: none.
  s.network.reservation.grant_always = false;
  TrafficRun ok(s);
  ok.run();
  EXPECT_EQ(ok.safety().collisions(), 0U);
  EXPECT_TRUE(ok.all_done());
}

// Head-on in a corridor with no room to pass: each waits for the cell the other
// holds, for ever. The deadlock monitor reports one cycle, open at the end.
TEST(TrafficRun, HeadOnCorridorDeadlockIsReported) {
  const GridMap corridor = GridMap::parse("type octile\nheight 1\nwidth 6\nmap\n......\n", "corridor");
  Scenario s = base_scenario(corridor, 1);
  s.vehicles = {{"east", {0, 0}, {{5, 0}}, false, 0.0, false, false, 0.0, 0},
                {"west", {5, 0}, {{0, 0}}, false, 0.0, false, false, 0.0, 0}};
  s.duration_s = 120.0;
  s.network.reservation.tie_break = ReservationParams::TieBreak::Priority;  // the old rule: nose to nose
  s.network.reservation.book_bays = false;
  finalize_scenario(s);
  TrafficRun run(s);
  run.run();
  EXPECT_FALSE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  ASSERT_EQ(run.deadlocks().deadlocks().size(), 1U);
  EXPECT_EQ(run.deadlocks().open(), 1U);
  EXPECT_EQ(run.deadlocks().deadlocks()[0].vehicles.size(), 2U);
}

// Loss on every link, duplicates and reordering: the vehicle still gets through,
// and the timeouts, leases and stale answers show the protocol at work.
TEST(TrafficRun, LossyLinksNeitherCollideNorStrand) {
  Scenario s = base_scenario(GridMap::open_grid(6, 6), 5);
  s.network.channel = {0.01, 0.05, 0.3, 0.2};
  s.network.vehicle_link = {0.01, 0.05, 0.3, 0.2};
  s.vehicles = {{"a", {0, 0}, {{5, 5}, {0, 0}}, false, 0.0, false, false, 0.0, 0},
                {"b", {5, 5}, {{0, 0}, {5, 5}}, false, 0.0, false, false, 0.0, 0},
                {"c", {0, 5}, {{5, 0}}, false, 0.0, false, false, 0.0, 0}};
  s.network.reservation.horizon = 3;
  finalize_scenario(s);
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  const ReservationCounters& c = run.network().reservation_stats();
  EXPECT_GT(c.reply_timeouts + c.lease_expiries, 0U);
  std::uint64_t timeouts = 0;
  for (const auto& o : run.outcomes()) timeouts += o.protocol->ask_timeouts;
  EXPECT_GT(timeouts, 0U);
}

// Vehicles that come later wait outside their entry until the cell lets them in,
// and leave at their last destination.
TEST(TrafficRun, EntriesQueueOutsideAndVehiclesLeave) {
  Scenario s = base_scenario(GridMap::open_grid(4, 4), 2);
  for (int i = 0; i < 4; ++i) {
    std::string name = "v";
    name += std::to_string(i);  // not "v" + ...: GCC 12 sees a false overlap there (-Wrestrict)
    s.vehicles.push_back({name, {0, 3}, {{3, 0}}, false, 1.0 + 0.1 * i, true, true, 0.0, 0});
  }
  finalize_scenario(s);
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  std::size_t enters = 0, leaves = 0;
  for (const MoveRecord& m : run.moves()) {
    enters += m.from ? 0 : 1;
    leaves += m.to ? 0 : 1;
  }
  EXPECT_EQ(enters, 4U);
  EXPECT_EQ(leaves, 4U);
  const auto o = run.outcomes();
  for (std::size_t i = 1; i < o.size(); ++i) EXPECT_GT(*o[i].entered_s, 1.0 + 0.1 * static_cast<double>(i) - 1e-9);
}

// The paper's §VI-A demo: g is cut off at first (the vehicle waits), then
// connected (it goes); then a new path is added and a cell of the used one
// removed, and the vehicle returns to s by the new path.
TEST(TrafficRun, ReconfigurableEnvironmentDemo) {
  Scenario s = read_scenario(AFADA_SOURCE_DIR "/scenarios/reconfigurable.yaml");
  TrafficRun run(s);
  run.run();
  ASSERT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  const auto& moves = run.moves();
  const double connect_s = s.events[0].t_s;
  ASSERT_GE(moves.size(), 2U);
  EXPECT_GT(moves[1].t_depart_s, connect_s) << "the vehicle waited while g was unreachable";
  // The way back uses the added cell and never the removed one after its removal.
  const Position added = s.events[1].cell, removed = s.events[2].cell;
  bool used_added = false;
  for (const MoveRecord& m : moves) {
    if (m.to == added) used_added = true;
    if (m.t_depart_s >= s.events[2].t_s) {
      EXPECT_NE(m.to, removed);
    }
  }
  EXPECT_TRUE(used_added);
}

// AFADA and self-nav on one dynamic scenario and seed see the same failures.
TEST(TrafficRun, SelfNavAndAfadaShareTheFailureProcess) {
  Scenario s = base_scenario(GridMap::open_grid(6, 6), 9);
  s.dynamics = FailureParams{0.05, 0.2, 1.0, 9};
  for (std::uint32_t v = 0; v < s.map.slot_count(); ++v) {
    const Position p = s.map.position_of(CellId{v});
    if (p.y == 2 || p.y == 3) s.may_fail.push_back(p);
  }
  s.vehicles = {{"r", {0, 0}, {{5, 5}, {0, 0}}, false, 0.0, false, false, 0.0, 0}};
  s.duration_s = 200.0;
  finalize_scenario(s);
  TrafficRun afada(s);
  afada.run();
  s.controller = Controller::SelfNav;
  TrafficRun self_nav(s);
  self_nav.run();
  ASSERT_NE(afada.failures(), nullptr);
  const auto& a = afada.failures()->history();
  const auto& b = self_nav.failures()->history();
  // Vehicles only mask failures where they stand; over a common stretch the
  // draws agree everywhere else. Compare events on cells neither robot ever held.
  std::set<Position> touched;
  for (const auto* run : {&afada, &self_nav}) {
    for (const MoveRecord& m : run->moves()) {
      if (m.from) touched.insert(*m.from);
      if (m.to) touched.insert(*m.to);
    }
  }
  const double common = std::min(afada.end_s(), self_nav.end_s()) + afada.warmup_s();
  auto untouched = [&](const std::vector<FailureEvent>& h) {
    std::vector<std::tuple<double, Position, bool>> out;
    for (const FailureEvent& e : h) {
      if (e.t_s <= common && touched.count(e.cell) == 0) out.emplace_back(e.t_s - afada.warmup_s(), e.cell, e.failed);
    }
    return out;
  };
  EXPECT_FALSE(untouched(a).empty());
  EXPECT_EQ(untouched(a), untouched(b));
  EXPECT_TRUE(afada.all_done());
  EXPECT_EQ(afada.safety().illegal_moves(), 0U);
}

// One seed, one result: the same scenario twice gives byte-identical outputs.
TEST(TrafficRun, DeterministicOutputs) {
  Scenario s = base_scenario(testing::random_map(4, 10, 10, 0.1, 0.0), 4);
  s.network.channel = {0.005, 0.02, 0.1, 0.05};
  Rng rng(4, StreamPurpose::Test);
  add_random_vehicles(s, 6, rng);
  finalize_scenario(s);
  TrafficRun a(s), b(s);
  a.run();
  b.run();
  EXPECT_EQ(moves_csv(a), moves_csv(b));
  EXPECT_EQ(traffic_metrics(a, {}).dump(), traffic_metrics(b, {}).dump());
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

Scenario scenario_from(const std::string& yaml) {
  return parse_scenario(yaml, "regression.yaml", AFADA_SOURCE_DIR "/networks");
}

// Regressions found by review: each used to break a rule of the protocol.
// A cell removed and plugged in again had forgotten its promise to A and promised
// itself to B as well (rule 4 now covers re-added cells).
TEST(TrafficRunRegression, ReaddedCellIsQuietFirst) {
  for (double remove_at : {0.70, 0.72, 0.74, 0.76}) {
    Scenario s = scenario_from(
        "map: corridor-6.map\nseed: 1\nduration_s: 60\n"
        "vehicle_link: {latency_s: 0.2}\nprotocol: {ask_timeout_s: 1.2, use_window_s: 1.2}\n"
        "events:\n  - {t_s: " +
        std::to_string(remove_at) + ", remove: [1, 0]}\n  - {t_s: " + std::to_string(remove_at + 0.01) +
        ", add: [1, 0]}\n"
        "vehicles:\n"
        "  - {name: A, start: [0, 0], destinations: [[0, 0], [1, 0], [0, 0]], dwell_s: 0.1}\n"
        "  - {name: B, start: [2, 0], destinations: [[2, 0], [1, 0], [2, 0]], dwell_s: 0.2}\n");
    TrafficRun run(s);
    run.run();
    EXPECT_EQ(run.safety().collisions(), 0U) << remove_at;
    EXPECT_EQ(run.safety().illegal_moves(), 0U) << remove_at;
  }
}

// The entry cell said "come in" and then failed before the answer arrived: the
// vehicle now looks before it enters, and enters once the cell is back.
TEST(TrafficRunRegression, VehicleLooksBeforeEntering) {
  Scenario s = scenario_from(
      "map: corridor-6.map\nseed: 1\nduration_s: 60\n"
      "vehicle_link: {latency_s: 0.2}\nprotocol: {ask_timeout_s: 1.2, use_window_s: 1.2}\n"
      "events:\n  - {t_s: 1.3, crash: [0, 0]}\n  - {t_s: 5.0, recover: [0, 0]}\n"
      "vehicles:\n  - {name: A, start: [0, 0], destinations: [[2, 0]], enter_s: 1.0}\n");
  TrafficRun run(s);
  run.run();
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  EXPECT_TRUE(run.all_done());
  EXPECT_GT(run.moves().front().t_arrive_s, 5.0);
}

// A vehicle parked on an entry cell is asked to make way for one waiting outside.
TEST(TrafficRunRegression, ParkedVehicleMakesWayAtTheEntry) {
  Scenario s = scenario_from(
      "map: open-8x8.map\nseed: 1\nduration_s: 600\n"
      "vehicles:\n  - {name: A, start: [2, 2], destinations: [[0, 0]]}\n"
      "  - {name: B, start: [0, 0], destinations: [[2, 2]], enter_s: 10}\n");
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
}

// Timeouts that the links' delays make hopeless are refused before the run.
TEST(TrafficRunRegression, HopelessTimeoutsAreRefused) {
  EXPECT_THROW(scenario_from("map: open-8x8.map\nvehicle_link: {latency_s: 0.3}\n"
                             "vehicles:\n  - {start: [0, 0], destinations: [[1, 1]]}\n"),
               InputError);
  EXPECT_THROW(scenario_from("map: open-8x8.map\nchannel: {latency_s: 0.05, jitter_s: 0.05}\n"
                             "protocol: {reservation: multi, horizon: 8}\n"
                             "vehicles:\n  - {start: [0, 0], destinations: [[1, 1]]}\n"),
               InputError);
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// Per-cell move times: a move takes the mean of its two cells' times, and the
// protocol's longest move follows the slowest cell.
TEST(TrafficRun, SlowCellsTakeLonger) {
  Scenario s = parse_scenario(
      "map: corridor-6.map\nworld: {move_time_s: 1, cells: [{cell: [1, 0], move_time_s: 3}]}\n"
      "vehicles:\n  - {start: [0, 0], destinations: [[3, 0]]}\n",
      "slow.yaml", AFADA_SOURCE_DIR "/networks");
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, 3.0);
  TrafficRun run(s);
  run.run();
  ASSERT_TRUE(run.all_done());
  std::vector<double> durations;
  for (const MoveRecord& m : run.moves()) {
    if (m.from && m.to) durations.push_back(m.t_arrive_s - m.t_depart_s);
  }
  ASSERT_EQ(durations.size(), 3U);
  EXPECT_NEAR(durations[0], 2.0, 1e-6);
  EXPECT_NEAR(durations[1], 2.0, 1e-6);
  EXPECT_NEAR(durations[2], 1.0, 1e-6);
}

// A vehicle whose long stay in its bay has just ended has made no progress for
// only as long: `no_progress` counts from the end of the dwell, not from when it
// parked. Here the exit can no longer be reached (the aisle's top cell crashes
// while the vehicle is parked), so it makes no progress after its dwell; a run
// that ends 99 s after the dwell does not count it, one that ends 599 s after does.
TEST(TrafficRun, ProgressCountsFromTheEndOfADwell) {
  const auto run_for = [](double duration_s) {
    std::string yaml = "map: ../parking/demo-4x4.map\nduration_s: ";
    yaml += std::to_string(duration_s);
    yaml +=
        "\nevents:\n  - {t_s: 100, crash: [2, 0]}\nvehicles:\n"
        "  - {start: [1, 3], destinations: [[2, 3]], park: gradient, dwell_s: 400, leave: true}\n";
    Scenario s = parse_scenario(yaml, "dwell.yaml", AFADA_SOURCE_DIR "/networks");
    TrafficRun run(s);
    run.run();
    const auto o = run.outcomes();
    EXPECT_FALSE(o[0].done);
    EXPECT_TRUE(o[0].parked_s.has_value());
    return std::pair{o[0].no_progress, duration_s - (o[0].parked_s.value_or(0.0) + 400.0)};
  };
  const auto [soon, soon_s] = run_for(500);
  EXPECT_GT(soon_s, 60.0);
  EXPECT_LT(soon_s, 300.0);
  EXPECT_FALSE(soon);
  const auto [late, late_s] = run_for(1000);
  EXPECT_GT(late_s, 300.0);
  EXPECT_TRUE(late);
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// The failure process and scripted events on the same cells. The model: a cell
// that is removed, or crashed by a script, is out of the process's hands until it
// is added or recovered again (it then comes back correct); the process neither
// fails nor recovers it meanwhile, and its draws go on as before.
struct ScriptState {
  bool present = true;
  bool crashed = false;  // by a scripted crash
};

// The scripted state of `cell` just after scenario time `t_s` (events sorted).
ScriptState script_state(const Scenario& s, Position cell, double t_s) {
  ScriptState st;
  for (const ScriptedEvent& e : s.events) {
    if (e.t_s > t_s) break;
    if (e.cell != cell) continue;
    switch (e.kind) {
      case ScriptedEvent::Kind::Add: st = {true, false}; break;
      case ScriptedEvent::Kind::Remove: st = {false, false}; break;
      case ScriptedEvent::Kind::Crash: st.crashed = true; break;
      case ScriptedEvent::Kind::Recover: st.crashed = false; break;
    }
  }
  return st;
}

// Every failure or recovery the process made falls where the script left the
// cell to it, and at the end the floor is what both sources say together.
void expect_sources_agree(const TrafficRun& run, const std::string& what) {
  const Scenario& s = run.scenario();
  ASSERT_NE(run.failures(), nullptr) << what;
  for (const FailureEvent& e : run.failures()->history()) {
    const ScriptState st = script_state(s, e.cell, e.t_s - run.warmup_s());
    EXPECT_TRUE(st.present && !st.crashed)
        << what << ": the process " << (e.failed ? "failed " : "recovered ") << to_string(e.cell) << " at "
        << e.t_s - run.warmup_s() << " s, which the script had " << (st.present ? "crashed" : "removed");
  }
  for (Position c : s.may_fail) {
    const ScriptState st = script_state(s, c, run.end_s());
    const CellId id = s.map.id_of(c);
    EXPECT_EQ(run.network().is_present(id), st.present) << what << " " << to_string(c);
    EXPECT_EQ(run.network().is_crashed(id), st.present && (st.crashed || run.failures()->is_failed(c)))
        << what << " " << to_string(c);
    if (run.failures()->is_failed(c)) {
      EXPECT_TRUE(st.present && !st.crashed) << what << " " << to_string(c);
    }
  }
}

// The failure process recovered a cell an event had removed (a null cell).
TEST(FailuresAndEvents, ARemovedCellIsNotRecoveredByTheProcess) {
  Scenario s = parse_scenario(
      "map: open-8x8.map\nduration_s: 60\n"
      "dynamics: {p: 0.05, q: 0.5, cells: [[2, 4]]}\n"
      "events: [{t_s: 2, remove: [2, 4]}]\n"
      "vehicles:\n  - {start: [5, 0], destinations: [[3, 3]]}\n",
      "removed.yaml", AFADA_SOURCE_DIR "/networks");
  TrafficRun run(s);
  run.run();
  expect_sources_agree(run, "open-8x8");
  EXPECT_FALSE(run.network().is_present(s.map.id_of({2, 4})));

  Scenario d = parse_scenario(
      "map: dynamic-10x6.map\nseed: 10\nduration_s: 400\n"
      "dynamics: {p: 0.01, q: 0.05, cells: map}\n"
      "events: [{t_s: 100, remove: [4, 3]}]\n"
      "vehicles:\n  - {name: robot, start: s, destinations: [g, s, g, s, g, s]}\n",
      "dynamic.yaml", AFADA_SOURCE_DIR "/networks");
  TrafficRun dyn(d);
  dyn.run();
  expect_sources_agree(dyn, "dynamic-10x6");
}

// Random scripts of add, remove, crash and recover on the cells the process draws
// for, at times between its draws, in every order the script allows.
TEST(FailuresAndEvents, BothSourcesAgreeInAnyOrder) {
  const std::vector<Position> cells{{2, 3}, {3, 3}, {2, 4}, {3, 4}};
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed, StreamPurpose::Test);
    Scenario s = base_scenario(GridMap::open_grid(6, 6), seed);
    s.dynamics = FailureParams{0.3, 0.3, 1.0, seed};
    s.may_fail = cells;
    s.vehicles = {{"r", {0, 0}, {{5, 0}, {0, 0}, {5, 0}}, false, 0.0, false, false, 0.0, 0}};
    s.duration_s = 60.0;
    std::vector<ScriptState> st(cells.size());
    for (int k = 0; k < 30; ++k) {
      const std::size_t i = rng.below(cells.size());
      ScriptedEvent e;
      e.cell = cells[i];
      e.t_s = 0.5 + 1.5 * k;  // never at a draw (whole seconds after the warm-up)
      if (!st[i].present) {
        e.kind = ScriptedEvent::Kind::Add;
        st[i] = {true, false};
      } else if (st[i].crashed) {
        e.kind = rng.bernoulli(0.5) ? ScriptedEvent::Kind::Recover : ScriptedEvent::Kind::Remove;
        st[i] = {e.kind == ScriptedEvent::Kind::Recover, false};
      } else {
        e.kind = rng.bernoulli(0.5) ? ScriptedEvent::Kind::Crash : ScriptedEvent::Kind::Remove;
        st[i] = {e.kind == ScriptedEvent::Kind::Crash, e.kind == ScriptedEvent::Kind::Crash};
      }
      s.events.push_back(e);
    }
    s.events = validate_events(s.map, std::move(s.events), "test");
    finalize_scenario(s);
    TrafficRun run(s);
    run.run();
    expect_sources_agree(run, "seed " + std::to_string(seed));
    EXPECT_EQ(run.safety().collisions(), 0U) << "seed " << seed;
  }
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// moves.csv has a row for every step, those still under way at the end included
// (an empty t_arrive_s: the vehicle holds both cells until the end), so that the
// timeline rebuilt from the file alone has the last cells held.
TEST(MovesCsv, MovesUnderWayAtTheEndHaveARowWithoutArrival) {
  for (const double duration_s : {3.5, 4.0, 60.0}) {
    Scenario s = parse_scenario("map: open-8x8.map\nduration_s: " + std::to_string(duration_s) +
                                    "\nvehicles:\n  - {name: a, start: [0, 0], destinations: [[7, 0]]}\n"
                                    "  - {name: b, start: [0, 7], destinations: [[7, 7]], enter_s: 0.25}\n",
                                "moves.yaml", AFADA_SOURCE_DIR "/networks");
    TrafficRun run(s);
    run.run();
    std::uint64_t steps = 0;
    for (const VehicleOutcome& o : run.outcomes()) steps += o.steps;
    std::istringstream text(moves_csv(run));
    std::string line;
    std::getline(text, line);
    std::size_t moves = 0, unfinished = 0;
    while (std::getline(text, line)) {
      std::vector<std::string> f;
      std::stringstream fields(line);
      for (std::string c; std::getline(fields, c, ',');) f.push_back(c);
      if (line.back() == ',') f.emplace_back();
      ASSERT_EQ(f.size(), 7U) << line;
      const bool move = !f[3].empty() && !f[5].empty();
      moves += move ? 1 : 0;
      if (f[2].empty()) {
        ++unfinished;
        EXPECT_TRUE(move) << "only a move can be under way: " << line;
        EXPECT_LE(std::stod(f[1]), run.end_s()) << line;
      }
    }
    EXPECT_EQ(moves, steps) << duration_s << " s: a row per step";
    if (duration_s == 3.5) {
      EXPECT_GE(unfinished, 1U) << "half a second into a one-second move";
    }
    if (duration_s == 60.0) {
      EXPECT_EQ(unfinished, 0U);
    }
  }
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// A scripted crash of the cell a vehicle is moving onto is a physical fault, not a
// protocol error: it is counted apart (failed_during_move), and illegal_moves
// keeps only moves that started into a cell already failed (never, here: a
// vehicle looks before it moves).
TEST(FailedDuringMove, ACrashUnderAnArrivingVehicleIsNoIllegalMove) {
  std::size_t faults = 0;
  for (int k = 2; k <= 14; ++k) {
    const double crash_s = 0.25 * k;
    Scenario s = parse_scenario("map: corridor-6.map\nduration_s: 30\nevents: [{t_s: " + std::to_string(crash_s) +
                                    ", crash: [2, 0]}]\n"
                                    "vehicles:\n  - {start: [0, 0], destinations: [[1, 0]]}\n"
                                    "  - {start: [5, 0], destinations: [[2, 0]]}\n",
                                "crash.yaml", AFADA_SOURCE_DIR "/networks");
    TrafficRun run(s);
    run.run();
    const auto j = traffic_metrics(run, {});
    const std::string what = "crash at " + std::to_string(crash_s) + " s";
    EXPECT_EQ(j["illegal_moves"], 0) << what;
    EXPECT_EQ(j["illegal_moves_by_kind"]["into_failed_cell"], 0) << what;
    ASSERT_TRUE(j.contains("failed_during_move")) << what;
    const std::size_t n = j["failed_during_move"]["moves"].get<std::size_t>();
    EXPECT_EQ(n, j["failed_during_move"]["first"].size()) << what;
    EXPECT_EQ(j["violations"].size(), 0U) << what;
    faults += n;
  }
  EXPECT_GT(faults, 0U) << "some crash fell while the second vehicle was on its way onto (2,0)";
}

}  // namespace
}  // namespace afada
