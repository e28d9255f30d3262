// DeadlockMonitor: knots of the wait-for graph (from wants and physical holders),
// their duration and openness, and stalls.
#include <gtest/gtest.h>

#include "monitors/deadlock_monitor.hpp"
#include "monitors/safety_monitor.hpp"
#include "worlds/grid_world.hpp"

namespace afada {
namespace {

struct Corridor {
  Corridor() : map(GridMap::open_grid(6, 1)), world(q, {1.0, 0.0, 1, {}}), safety(map, q), deadlocks(q, {10.0, 300.0}) {
    world.add_observer(safety);
    world.add_observer(deadlocks);
  }
  void at(double t_s) { q.run_until(from_seconds(t_s)); }
  GridMap map;
  EventQueue q;
  GridWorld world;
  SafetyMonitor safety;
  DeadlockMonitor deadlocks;
};

TEST(DeadlockMonitor, AHeadOnStandoffIsADeadlockOnceItLastsTdl) {
  Corridor c;
  c.world.enter(VehicleId{1}, {2, 0});
  c.world.enter(VehicleId{2}, {3, 0});
  c.at(5);
  c.deadlocks.set_wanted(VehicleId{1}, Position{3, 0});  // each wants the other's cell
  c.deadlocks.set_wanted(VehicleId{2}, Position{2, 0});
  c.at(14.9);
  EXPECT_TRUE(c.deadlocks.deadlocks().empty());  // 9.9 s: still just a wait
  c.at(20);
  ASSERT_EQ(c.deadlocks.deadlocks().size(), 1U);
  EXPECT_EQ(c.deadlocks.open(), 1U);
  EXPECT_EQ(c.deadlocks.deadlocks()[0].vehicles, (std::vector<VehicleId>{VehicleId{1}, VehicleId{2}}));
  EXPECT_DOUBLE_EQ(c.deadlocks.deadlocks()[0].start_s, 5.0);
  // Resolved: v2 backs off (its want changes), at t = 32.
  c.at(32);
  c.deadlocks.set_wanted(VehicleId{2}, Position{4, 0});
  ASSERT_EQ(c.deadlocks.deadlocks().size(), 1U);
  EXPECT_EQ(c.deadlocks.open(), 0U);
  EXPECT_DOUBLE_EQ(*c.deadlocks.deadlocks()[0].end_s, 32.0);
  EXPECT_DOUBLE_EQ(c.deadlocks.total_s(), 27.0);
}

TEST(DeadlockMonitor, AShortWaitAndAChainAreNoDeadlock) {
  Corridor c;
  c.world.enter(VehicleId{1}, {1, 0});
  c.world.enter(VehicleId{2}, {2, 0});
  c.world.enter(VehicleId{3}, {3, 0});
  c.deadlocks.set_wanted(VehicleId{1}, Position{2, 0});  // a chain 1 -> 2 -> 3, no cycle
  c.deadlocks.set_wanted(VehicleId{2}, Position{3, 0});
  c.at(50);
  EXPECT_TRUE(c.deadlocks.deadlocks().empty());
  c.deadlocks.set_wanted(VehicleId{3}, Position{2, 0});  // closes a cycle 2 <-> 3 ...
  c.at(55);
  c.world.start_move(VehicleId{3}, Direction::East);  // ... that ends by a move after 5 s
  c.at(100);
  EXPECT_TRUE(c.deadlocks.deadlocks().empty());
}

TEST(DeadlockMonitor, ACycleOfThreeAroundABlockIsFound) {
  EventQueue q;
  const GridMap map = GridMap::open_grid(2, 2);
  GridWorld world(q, {});
  SafetyMonitor safety(map, q);
  DeadlockMonitor d(q, {10.0, 300.0});
  world.add_observer(d);  // before the safety monitor: the order must not matter
  world.add_observer(safety);
  world.enter(VehicleId{1}, {0, 0});
  world.enter(VehicleId{2}, {1, 0});
  world.enter(VehicleId{3}, {1, 1});
  d.set_wanted(VehicleId{1}, Position{1, 0});
  d.set_wanted(VehicleId{2}, Position{1, 1});
  d.set_wanted(VehicleId{3}, Position{0, 0});
  q.run_until(from_seconds(60));
  ASSERT_EQ(d.deadlocks().size(), 1U);
  EXPECT_EQ(d.deadlocks()[0].vehicles.size(), 3U);
  EXPECT_EQ(d.open(), 1U);
}

TEST(DeadlockMonitor, ARetryWithinOneInstantDoesNotRestartTheClock) {
  Corridor c;
  c.world.enter(VehicleId{1}, {2, 0});
  c.world.enter(VehicleId{2}, {3, 0});
  c.deadlocks.set_wanted(VehicleId{1}, Position{3, 0});
  c.deadlocks.set_wanted(VehicleId{2}, Position{2, 0});
  for (int t = 4; t <= 40; t += 4) {  // v2 gives up and asks again every 4 s, at one instant
    c.at(t);
    c.deadlocks.set_wanted(VehicleId{2}, std::nullopt);
    c.deadlocks.set_wanted(VehicleId{2}, Position{2, 0});
  }
  ASSERT_EQ(c.deadlocks.deadlocks().size(), 1U);
  EXPECT_DOUBLE_EQ(c.deadlocks.deadlocks()[0].start_s, 0.0);
  EXPECT_EQ(c.deadlocks.open(), 1U);
}

// A 3x2 block, full but for nothing: v1..v6 stand on every cell.
struct Block {
  Block() : map(GridMap::open_grid(3, 2)), world(q, {1.0, 0.0, 1, {}}), deadlocks(q, {10.0, 300.0}) {
    world.add_observer(deadlocks);
    std::uint32_t v = 1;
    for (int y = 0; y < 2; ++y) {
      for (int x = 0; x < 3; ++x) world.enter(VehicleId{v++}, {x, y});
    }
  }
  void at(double t_s) { q.run_until(from_seconds(t_s)); }
  GridMap map;
  EventQueue q;
  GridWorld world;
  DeadlockMonitor deadlocks;
};

// v2 (1,0) is sent one way, then the other (a cell's random detour after a
// refusal): to v1 (0,0) or to v3 (2,0), which both wait for v2. It never wants one
// cell for long, so no single cycle lasts, but no vehicle of the three can move.
TEST(DeadlockMonitor, AVehicleThatTriesOneWayThenAnotherIsStillCaught) {
  Block b;
  b.deadlocks.set_wanted(VehicleId{1}, Position{1, 0});
  b.deadlocks.set_wanted(VehicleId{3}, Position{1, 0});
  for (int t = 0; t <= 60; t += 3) {
    b.at(t);
    b.deadlocks.set_wanted(VehicleId{2}, t % 2 == 0 ? Position{0, 0} : Position{2, 0});
    b.at(t + 1.5);
    b.deadlocks.set_wanted(VehicleId{2}, t % 2 == 0 ? Position{2, 0} : Position{0, 0});
  }
  b.deadlocks.set_wanted(VehicleId{5}, Position{1, 0});  // (1,1) waits for v2
  b.at(70);
  // The knot is v1, v2 and v3; v5 is caught behind it, not part of it.
  ASSERT_EQ(b.deadlocks.deadlocks().size(), 1U);
  EXPECT_EQ(b.deadlocks.deadlocks()[0].vehicles, (std::vector<VehicleId>{VehicleId{1}, VehicleId{2}, VehicleId{3}}));
  EXPECT_DOUBLE_EQ(b.deadlocks.deadlocks()[0].start_s, 1.5);
}

// Two ways out for v1: one to v2, which waits for v1 (a cycle), one to v3, which
// waits for nobody. v1 may yet go by v3's cell, so there is no deadlock.
TEST(DeadlockMonitor, ACycleWithAWayOutIsNoDeadlock) {
  Block b;
  b.deadlocks.set_wanted(VehicleId{1}, Position{1, 0});
  b.deadlocks.set_wanted(VehicleId{1}, Position{0, 1});
  b.deadlocks.set_wanted(VehicleId{2}, Position{0, 0});
  b.at(60);
  EXPECT_TRUE(b.deadlocks.deadlocks().empty());
  // v4 on (0,1) now waits for v1: every way out of the set {v1, v2, v4} is closed.
  b.deadlocks.set_wanted(VehicleId{4}, Position{0, 0});
  b.at(120);
  ASSERT_EQ(b.deadlocks.deadlocks().size(), 1U);
  EXPECT_EQ(b.deadlocks.deadlocks()[0].vehicles, (std::vector<VehicleId>{VehicleId{1}, VehicleId{2}, VehicleId{4}}));
  EXPECT_DOUBLE_EQ(b.deadlocks.deadlocks()[0].start_s, 60.0);
  // A wanted cell that empties frees the knot: v3 leaves, v2 may now go there.
  b.deadlocks.set_wanted(VehicleId{2}, Position{2, 0});
  b.world.leave(VehicleId{3});
  b.at(130);
  ASSERT_EQ(b.deadlocks.deadlocks().size(), 1U);
  EXPECT_EQ(b.deadlocks.open(), 0U);
  EXPECT_DOUBLE_EQ(*b.deadlocks.deadlocks()[0].end_s, 120.0);
}

// A vehicle that waits for one that does not wait (parked for its dwell time, say)
// is not deadlocked, however long it waits; once it moves, what it wanted is over.
TEST(DeadlockMonitor, WaitingForAVehicleThatDoesNotWaitIsNoDeadlock) {
  Block b;
  b.deadlocks.set_wanted(VehicleId{1}, Position{1, 0});
  b.deadlocks.set_wanted(VehicleId{2}, Position{2, 0});  // v3 waits for nothing
  b.at(1000);
  EXPECT_TRUE(b.deadlocks.deadlocks().empty());
  b.world.leave(VehicleId{3});
  b.world.start_move(VehicleId{2}, Direction::East);
  b.at(1001);
  b.deadlocks.set_wanted(VehicleId{6}, Position{2, 0});  // (2,1) wants the cell v2 moves to
  b.deadlocks.set_wanted(VehicleId{2}, Position{2, 1});
  b.at(1100);
  ASSERT_EQ(b.deadlocks.deadlocks().size(), 1U);  // v2 and v6 face each other
  EXPECT_EQ(b.deadlocks.deadlocks()[0].vehicles, (std::vector<VehicleId>{VehicleId{2}, VehicleId{6}}));
}

TEST(DeadlockMonitor, WantsToldBeforeEntryAndWorkThatResumesAreKept) {
  Corridor c;
  c.deadlocks.set_work_left(VehicleId{1}, false);  // a parked vehicle, told before it enters
  c.world.enter(VehicleId{1}, {0, 0});
  c.at(1000);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 0U);
  c.deadlocks.set_work_left(VehicleId{1}, true);  // new work: idle from now on
  c.at(1200);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 0U);
  c.at(1300);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 1U);
}

TEST(DeadlockMonitor, StallsNeedWorkLeftAndThreeHundredSeconds) {
  Corridor c;
  c.world.enter(VehicleId{1}, {0, 0});
  c.world.enter(VehicleId{2}, {5, 0});
  c.deadlocks.set_work_left(VehicleId{2}, false);  // done: parked, not stalled
  c.at(299);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 0U);
  c.at(400);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 1U);
  EXPECT_EQ(c.deadlocks.stalls().episodes, 1U);
  c.world.start_move(VehicleId{1}, Direction::East);
  EXPECT_DOUBLE_EQ(c.deadlocks.stalls().longest_s, 400.0);
  c.at(1000);  // idle again from t = 400
  EXPECT_EQ(c.deadlocks.stalls().episodes, 2U);
  EXPECT_EQ(c.deadlocks.stalls().vehicles, 1U);
}

}  // namespace
}  // namespace afada
