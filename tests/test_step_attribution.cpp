// Where a robot's steps above the optimum went (experiments/step_attribution.hpp),
// on hand-built traces over the paper's fields: every category on its own, and the
// categories adding up to steps - optimum.
#include "experiments/step_attribution.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace afada {
namespace {

const std::string kNetworks = std::string(AFADA_SOURCE_DIR) + "/networks/";

// A trace: the robot enters on the first cell at 0, and each move k departs at
// depart[k] (default: k) and takes one second.
std::vector<MoveRecord> trace(const std::vector<Position>& cells, std::vector<double> depart = {}) {
  std::vector<MoveRecord> out;
  out.push_back({VehicleId{0}, 0.0, 0.0, std::nullopt, cells.front()});
  for (std::size_t k = 1; k < cells.size(); ++k) {
    const double t = depart.empty() ? static_cast<double>(k - 1) : depart[k - 1];
    out.push_back({VehicleId{0}, t, t + 1.0, cells[k - 1], cells[k]});
  }
  return out;
}

void expect_adds_up(const StepAttribution& a) {
  EXPECT_EQ(a.optimal_steps + a.lost(), a.steps)
      << "detour " << a.detour << " approach " << a.approach << " new " << a.new_failure << " stale " << a.stale
      << " disconnected " << a.disconnected << " other " << a.other;
}

class SimpleLoop : public ::testing::Test {
 protected:
  // sx.x   s (0,0), g (3,1), may fail (1,0) and (3,0); top 4 moves, bottom 6.
  // .@@g
  // ....
  GridMap map = GridMap::read(kNetworks + "simple-loop.map");
  Position s{0, 0}, g{3, 1};
  std::vector<Position> top = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}};
  std::vector<Position> bottom = {{0, 0}, {0, 1}, {0, 2}, {1, 2}, {2, 2}, {3, 2}, {3, 1}};
};

TEST_F(SimpleLoop, TheShortestWayLosesNothing) {
  const StepAttribution a = attribute_steps(map, s, {g}, trace(top), {}, 4.0);
  EXPECT_EQ(a.optimal_steps, 4U);
  EXPECT_EQ(a.steps, 4U);
  EXPECT_EQ(a.lost(), 0U);
  EXPECT_DOUBLE_EQ(a.wait_s, 0.0);
}

TEST_F(SimpleLoop, RoundTripsCountEveryLegFromWhereTheLastEnded) {
  std::vector<Position> there_and_back = top;
  for (auto it = top.rbegin() + 1; it != top.rend(); ++it) there_and_back.push_back(*it);
  const StepAttribution a = attribute_steps(map, s, {g, s}, trace(there_and_back), {}, 8.0);
  EXPECT_EQ(a.optimal_steps, 8U);
  EXPECT_EQ(a.lost(), 0U);
  expect_adds_up(a);
}

TEST_F(SimpleLoop, TheWayRoundAFailedCellIsADetour) {
  const StepAttribution a = attribute_steps(map, s, {g}, trace(bottom), {{0.0, {1, 0}, true}}, 6.0);
  EXPECT_EQ(a.detour, 2U);
  EXPECT_EQ(a.lost(), 2U);
  expect_adds_up(a);
}

TEST_F(SimpleLoop, TheSameDetourWithNoFailureIsOther) {
  const StepAttribution a = attribute_steps(map, s, {g}, trace(bottom), {}, 6.0);
  EXPECT_EQ(a.other, 2U);
  expect_adds_up(a);
}

TEST_F(SimpleLoop, ADetourForACellThatHasRecoveredIsStale) {
  // (1,0) failed at 0 and was correct again at 0.5; the robot sets off at 1 round
  // the bottom as if it were still failed.
  std::vector<double> depart = {1, 2, 3, 4, 5, 6};
  const StepAttribution a =
      attribute_steps(map, s, {g}, trace(bottom, depart), {{0.0, {1, 0}, true}, {0.5, {1, 0}, false}}, 7.0);
  EXPECT_EQ(a.stale, 2U);
  EXPECT_EQ(a.lost(), 2U);
  EXPECT_DOUBLE_EQ(a.wait_s, 1.0);  // on s from 0 to 1
  expect_adds_up(a);
}

// Two steps towards (3,0), back, and round the bottom: 10 steps.
std::vector<Position> there_back_and_round() {
  return {{0, 0}, {1, 0}, {2, 0}, {1, 0}, {0, 0}, {0, 1}, {0, 2}, {1, 2}, {2, 2}, {3, 2}, {3, 1}};
}

TEST_F(SimpleLoop, TurningBackFromACellFailedBeforeTheApproachIsApproach) {
  const StepAttribution a = attribute_steps(map, s, {g}, trace(there_back_and_round()), {{0.0, {3, 0}, true}}, 10.0);
  EXPECT_EQ(a.steps, 10U);
  EXPECT_EQ(a.approach, 4U);  // two steps there, two back
  EXPECT_EQ(a.detour, 2U);    // then the bottom, 2 longer than the top
  expect_adds_up(a);
}

TEST_F(SimpleLoop, TurningBackFromACellThatFailedAfterTheApproachIsNewFailure) {
  // (3,0) fails at 1.5, when the robot is already on its way to (2,0).
  const StepAttribution a = attribute_steps(map, s, {g}, trace(there_back_and_round()), {{1.5, {3, 0}, true}}, 10.0);
  EXPECT_EQ(a.new_failure, 4U);
  EXPECT_EQ(a.approach, 0U);
  EXPECT_EQ(a.detour, 2U);
  expect_adds_up(a);
}

TEST_F(SimpleLoop, MovesThatDoNotChainAreRefused) {
  EXPECT_THROW(attribute_steps(map, s, {g}, trace({{0, 0}, {2, 0}}), {}, 1.0), std::invalid_argument);
}

TEST(StepAttribution, MovingAwayWhileCutOffIsDisconnectedAndWaitingIsTimed) {
  // ..x..   two-bridge: s (0,1), g (4,1); both bridges, (2,0) and (2,2), failed at
  // sx@xg   0; the robot steps up and back while cut off, (2,0) recovers at 4.5,
  // ..x..   and it goes over it at 5.
  const GridMap map = GridMap::read(kNetworks + "two-bridge.map");
  const std::vector<Position> way = {{0, 1}, {0, 0}, {0, 1}, {0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {4, 1}};
  const std::vector<double> depart = {0, 1, 5, 6, 7, 8, 9, 10};
  const std::vector<FailureEvent> failures = {{0.0, {2, 0}, true}, {0.0, {2, 2}, true}, {4.5, {2, 0}, false}};
  const StepAttribution a = attribute_steps(map, {0, 1}, {{4, 1}}, trace(way, depart), failures, 11.0);
  EXPECT_EQ(a.optimal_steps, 6U);
  EXPECT_EQ(a.steps, 8U);
  EXPECT_EQ(a.disconnected, 2U);
  EXPECT_EQ(a.lost(), 2U);
  EXPECT_DOUBLE_EQ(a.wait_s, 3.0);                // on (0,1) from 2 to 5
  EXPECT_DOUBLE_EQ(a.wait_disconnected_s, 2.5);   // of which cut off until 4.5
  expect_adds_up(a);
}

}  // namespace
}  // namespace afada
