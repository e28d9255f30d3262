// The self-nav baseline: shortest paths on its own map, detours around failures it
// sees, waiting while blocked, forgetting stale beliefs, and never an unsafe move.
#include <gtest/gtest.h>

#include <set>

#include "monitors/safety_monitor.hpp"
#include "vehicles/self_nav_vehicle.hpp"
#include "worlds/failure_process.hpp"
#include "worlds/grid_world.hpp"

namespace afada {
namespace {

struct Field {
  explicit Field(const std::string& rows)
      : map(GridMap::parse("type octile\nheight " + std::to_string(std::count(rows.begin(), rows.end(), '\n')) +
                               "\nwidth " + std::to_string(rows.find('\n')) + "\nmap\n" + rows,
                           "field")),
        world(q, {1.0, 0.0, 1, {}}),
        monitor(map, q, truth()) {
    world.add_observer(monitor);
  }
  FloorTruth truth() {
    return {[this](Position p) { return map.has_cell(p); }, [this](Position p) { return failed.count(p) != 0; }};
  }
  SelfNavVehicle& vehicle(Position start, std::vector<Position> goals) {
    v = std::make_unique<SelfNavVehicle>(VehicleId{1}, map, world, q, truth(), std::move(goals));
    world.add_observer(*v);
    v->start(start);
    return *v;
  }
  void run(double until_s) { q.run_until(from_seconds(until_s)); }
  GridMap map;
  EventQueue q;
  std::set<Position> failed;
  GridWorld world;
  SafetyMonitor monitor;
  std::unique_ptr<SelfNavVehicle> v;
};

TEST(SelfNavVehicle, RoundTripsTakeShortestPaths) {
  Field f("......\n");
  auto& v = f.vehicle({0, 0}, {{5, 0}, {0, 0}, {5, 0}});
  f.run(100);
  EXPECT_TRUE(v.done());
  EXPECT_EQ(v.steps(), 15U);
  EXPECT_EQ(*v.done_at_s(), 15.0);  // 1 s per move, no waiting
  EXPECT_TRUE(f.monitor.violations().empty());
}

TEST(SelfNavVehicle, DetoursAroundAFailureItMeets) {
  Field f("......\n......\n");
  f.failed = {{3, 0}};
  auto& v = f.vehicle({0, 0}, {{5, 0}});
  f.run(100);
  EXPECT_TRUE(v.done());
  // It plans the straight row, sees (3,0) failed from (2,0), and detours: 2 + 4 moves.
  EXPECT_EQ(v.steps(), 7U);
  EXPECT_GE(v.plans(), 2U);  // the first plan, and the replan at (2,0)
  EXPECT_TRUE(f.monitor.violations().empty());
}

TEST(SelfNavVehicle, WaitsWhileWhatItSeesBlocksEveryRouteThenGoes) {
  Field f("......\n");
  f.failed = {{3, 0}};
  auto& v = f.vehicle({0, 0}, {{5, 0}});
  f.run(30);
  EXPECT_FALSE(v.done());
  EXPECT_EQ(v.steps(), 2U);  // stopped next to the failure
  f.failed.clear();          // it recovers
  f.run(60);
  EXPECT_TRUE(v.done());
  EXPECT_EQ(v.steps(), 5U);
  EXPECT_TRUE(f.monitor.violations().empty());
}

TEST(SelfNavVehicle, ForgetsAFailureSeenLongAgoWhenNoOtherWayIsLeft) {
  Field f("......\n");
  f.failed = {{3, 0}};  // seen at the start, from (2,0)
  auto& v = f.vehicle({2, 0}, {{0, 0}, {5, 0}});
  f.run(1.5);
  f.failed.clear();  // recovers while the vehicle is away and cannot see it
  f.run(100);
  EXPECT_TRUE(v.done()) << "it must not wait forever on a stale belief";
  EXPECT_EQ(v.steps(), 7U);
  EXPECT_TRUE(f.monitor.violations().empty());
}

TEST(SelfNavVehicle, UnderThePapersFailureProcessItIsSafeAndReproducible) {
  auto trial = [](std::uint64_t seed) {
    Field f("........\n.@@..@@.\n........\n");
    std::vector<Position> may_fail{{1, 0}, {2, 0}, {5, 2}, {6, 2}, {3, 1}, {4, 1}};
    FailureProcess failures(
        f.q, may_fail, {0.05, 0.05, 1.0, seed}, [&f](Position p) { return f.monitor.held(p); },
        [&f](Position p, bool failed) { failed ? (void)f.failed.insert(p) : (void)f.failed.erase(p); });
    failures.start();
    auto& v = f.vehicle({0, 1}, {{7, 1}, {0, 1}, {7, 1}, {0, 1}, {7, 1}, {0, 1}});
    f.run(5000);
    EXPECT_TRUE(v.done()) << "seed " << seed;
    EXPECT_TRUE(f.monitor.violations().empty()) << "seed " << seed;
    EXPECT_FALSE(failures.history().empty());
    return std::pair{v.steps(), *v.done_at_s()};
  };
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto a = trial(seed);
    EXPECT_GE(a.first, 6U * 7U);  // never shorter than the failure-free optimum
    EXPECT_EQ(a, trial(seed));
  }
}

}  // namespace
}  // namespace afada
