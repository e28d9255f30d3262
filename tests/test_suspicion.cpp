// Suspicion (cells/connection_detector.hpp, routing.suspect_after_s): a cell routes
// around a neighbour that has gone silent for a while, or left a reservation
// unanswered, at once, and takes it back when it is heard again; routing still
// converges to the BFS tables from any state.
#include <gtest/gtest.h>

#include <utility>

#include "cells/cell_network.hpp"
#include "core/input_error.hpp"
#include "monitors/convergence_tracker.hpp"
#include "random_maps.hpp"
#include "routing_checks.hpp"
#include "sim/routing_run.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"

namespace afada {
namespace {

using testing::wrong_cells_by_full_check;

SimTime at(double s) { return from_seconds(s); }

TEST(SuspicionDetector, OffItBehavesAsBefore) {
  ConnectionDetector d(from_seconds(10.0));
  d.physical_connect(Direction::East);
  const auto h = d.heard(Direction::East, at(1));
  EXPECT_TRUE(h.came_up);
  EXPECT_EQ(h.check_at, at(11));
  EXPECT_FALSE(d.suspect(Direction::East)) << "no suspicion unless it is on";
  EXPECT_TRUE(d.is_usable(Direction::East));
  EXPECT_TRUE(d.check(at(11)).went_down.contains(Direction::East));
}

TEST(SuspicionDetector, ASilentNeighbourIsSuspectedThenDroppedAtTheTimeout) {
  ConnectionDetector d(from_seconds(10.0), from_seconds(2.5));
  d.physical_connect(Direction::East);
  const auto h = d.heard(Direction::East, at(1));
  ASSERT_EQ(h.check_at, at(3.5));
  const auto c = d.check(at(3.5));
  EXPECT_TRUE(c.suspected.contains(Direction::East));
  EXPECT_TRUE(c.went_down.empty());
  EXPECT_TRUE(d.is_up(Direction::East)) << "still up: its table is kept";
  EXPECT_FALSE(d.is_usable(Direction::East));
  ASSERT_EQ(c.check_at, at(11));
  EXPECT_TRUE(d.check(at(11)).went_down.contains(Direction::East));
  EXPECT_FALSE(d.is_suspected(Direction::East));
}

TEST(SuspicionDetector, ANeighbourHeardAgainIsClearedAndAnEarlierCheckReplacesALaterOne) {
  ConnectionDetector d(from_seconds(10.0), from_seconds(2.5));
  d.physical_connect(Direction::North);
  d.heard(Direction::North, at(0));
  EXPECT_TRUE(d.suspect(Direction::North)) << "an unanswered reservation";
  EXPECT_FALSE(d.suspect(Direction::North)) << "suspected once";
  EXPECT_TRUE(d.check(at(2.5)).suspected.empty()) << "already suspected";  // next check: the timeout, at 10
  const auto h = d.heard(Direction::North, at(4));
  EXPECT_TRUE(h.cleared);
  EXPECT_TRUE(d.is_usable(Direction::North));
  ASSERT_EQ(h.check_at, at(6.5)) << "earlier than the pending check at 10";
  EXPECT_TRUE(d.check(at(10)).suspected.empty()) << "the check it replaced is void";
  EXPECT_TRUE(d.check(at(6.5)).suspected.contains(Direction::North));
}

using testing::Floor;

CellNetworkParams suspecting(double suspect_after_s) {
  CellNetworkParams p;
  p.suspect_after_s = suspect_after_s;
  return p;
}

TEST(Suspicion, ACrashedNeighbourIsRoutedAroundWithinOneRoundAndTakenBackWhenItAnswers) {
  for (const double suspect : {0.0, 2.5}) {
    Floor f(GridMap::open_grid(5, 5), suspecting(suspect));
    f.run_to(100);
    ASSERT_EQ(wrong_cells_by_full_check(f.net), 0U);
    f.net.crash_cell({2, 2});
    // Its neighbours last heard it at most a routing period (2 s) before the crash:
    // suspected by 2.5 s after, then one more round.
    f.run_to(100 + 2.5 + 2.0);
    if (suspect > 0) {
      EXPECT_EQ(wrong_cells_by_full_check(f.net), 0U) << "every table is the BFS of the live floor";
      EXPECT_TRUE(f.detector({2, 1}).is_up(Direction::South)) << "not dropped before the timeout";
      EXPECT_TRUE(f.detector({2, 1}).is_suspected(Direction::South));
    } else {
      EXPECT_GT(wrong_cells_by_full_check(f.net), 0U) << "without suspicion: routed through until the timeout";
    }
    if (suspect == 0) continue;
    f.net.recover_cell({2, 2});  // before the 10 s timeout
    f.run_to(105 + 2.0);
    EXPECT_EQ(wrong_cells_by_full_check(f.net), 0U) << "suspect " << suspect;
    EXPECT_FALSE(f.detector({2, 1}).is_suspected(Direction::South));
    EXPECT_EQ(f.net.cell(f.map.id_of({2, 1}))->routing().next(f.map.id_of({2, 3})),
              static_cast<std::uint8_t>(index(Direction::South)))
        << "routed through the recovered cell again";
  }
}

TEST(Suspicion, RoutingStillSelfStabilizesFromCorruptedStateWithSuspicionOn) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const GridMap map = testing::random_map(500 + seed, 10, 8, 0.2, 0.1);
    RoutingRunConfig c;
    c.network.seed = seed;
    c.network.corrupt_start = true;
    c.network.suspect_after_s = 2.5;
    c.network.recovery = seed % 2 == 0 ? RecoveryState::Corrupt : RecoveryState::Keep;
    Position victim{5, 4};
    while (!map.has_cell(victim)) ++victim.x;
    c.events = {{ScriptedEvent::Kind::Crash, victim, 200.0}, {ScriptedEvent::Kind::Recover, victim, 204.0}};
    RoutingRun run(map, Topology(map).stats(), c);
    run.run();
    for (const EventOutcome& o : run.outcomes()) {
      EXPECT_TRUE(o.converged_after_s.has_value()) << map.name() << ": " << o.kind << " at " << o.t_s;
    }
    EXPECT_TRUE(run.tracker().converged()) << map.name();
    EXPECT_EQ(wrong_cells_by_full_check(run.network()), 0U) << map.name();
  }
}

// The reservation hook (cell_reservation.cpp): a request the neighbour leaves
// unanswered suspects it at once, long before it has been silent for
// suspect_after_s (9 s here).
TEST(Suspicion, AnUnansweredReservationSendsTheRobotRoundAtOnce) {
  const std::filesystem::path scenarios = std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios";
  const std::string yaml =
      "map: ../networks/simple-loop.map\n"
      "routing: {suspect_after_s: 9}\n"
      "protocol: {random_choice: 0}\n"
      "events:\n  - {t_s: 0, crash: [1, 0]}\n"
      "vehicles:\n  - {name: r, start: s, destinations: [g]}\n";
  Scenario sc = parse_scenario(yaml, "s.yaml", scenarios);
  finalize_scenario(sc);
  TrafficRun run(std::move(sc));
  run.run();
  ASSERT_TRUE(run.all_done());
  std::vector<MoveRecord> moves;
  for (const MoveRecord& m : run.moves()) {
    if (m.from && m.to) moves.push_back(m);
  }
  ASSERT_FALSE(moves.empty());
  EXPECT_EQ(*moves.front().to, (Position{0, 1})) << "round the bottom";
  EXPECT_LT(moves.front().t_depart_s, 3.0) << "after the reply timeout and a retry, not after the silence";
  EXPECT_EQ(moves.size(), 6U);
}

TEST(Suspicion, TheScenarioKeyIsReadAndABadValueNamesItsLine) {
  const std::filesystem::path scenarios = std::filesystem::path(AFADA_SOURCE_DIR) / "scenarios";
  const std::string head = "map: ../networks/two-loop.map\nvehicles:\n  - {name: r, start: s, destinations: [g]}\n";
  const Scenario s = parse_scenario(head + "routing: {suspect_after_s: 2.5}\n", "s.yaml", scenarios);
  EXPECT_EQ(s.network.suspect_after_s, 2.5);
  EXPECT_EQ(parse_scenario(head, "s.yaml", scenarios).network.suspect_after_s, 0.0) << "off by default";
  try {
    parse_scenario(head + "routing:\n  period_s: 2\n  suspect_after_s: 1\n", "s.yaml", scenarios);
    FAIL() << "a suspicion shorter than a live neighbour's silence was taken";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 6) << e.what();
    EXPECT_NE(std::string(e.what()).find("suspect_after_s"), std::string::npos) << e.what();
  }
}

TEST(Suspicion, TheScenarioKeyIsCheckedAgainstTheTiming) {
  CellNetworkParams p;
  p.suspect_after_s = 2.5;
  EXPECT_FALSE(detection_timing_problem(p).has_value());
  p.suspect_after_s = 1.5;  // a live neighbour is silent for up to the routing period, 2 s
  EXPECT_TRUE(detection_timing_problem(p).has_value());
  p.suspect_after_s = 10.0;  // not below the timeout
  EXPECT_TRUE(detection_timing_problem(p).has_value());
}

}  // namespace
}  // namespace afada
