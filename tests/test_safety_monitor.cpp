// SafetyMonitor: it must fire on every unsafe physical situation and stay quiet on
// safe ones, judging only from world events.
#include <gtest/gtest.h>

#include "monitors/safety_monitor.hpp"
#include "worlds/grid_world.hpp"

namespace afada {
namespace {

struct Scene {
  explicit Scene(const std::string& rows, FloorTruth floor = {}) : map(parse(rows)), world(q, {1.0, 0.0, 1, {}}) {
    monitor = std::make_unique<SafetyMonitor>(map, q, std::move(floor));
    world.add_observer(*monitor);
  }
  static GridMap parse(const std::string& rows) {
    const auto width = rows.find('\n');
    const auto height = static_cast<std::size_t>(std::count(rows.begin(), rows.end(), '\n'));
    return GridMap::parse(
        "type afada\nheight " + std::to_string(height) + "\nwidth " + std::to_string(width) + "\nmap\n" + rows,
        "scene");
  }
  void move(std::uint32_t v, Direction d) { world.start_move(VehicleId{v}, d); }
  void settle() { q.run_until(q.now() + from_seconds(1.0)); }
  GridMap map;
  EventQueue q;
  GridWorld world;
  std::unique_ptr<SafetyMonitor> monitor;
};

TEST(SafetyMonitor, FollowingIntoAFreedCellIsSafe) {
  Scene s("....\n");
  s.world.enter(VehicleId{1}, {1, 0});
  s.world.enter(VehicleId{2}, {0, 0});
  s.move(1, Direction::East);
  s.settle();                  // v1 has left (1,0)
  s.move(2, Direction::East);  // so v2 may take it
  s.settle();
  s.world.leave(VehicleId{1});
  s.world.leave(VehicleId{2});
  EXPECT_TRUE(s.monitor->violations().empty()) << s.monitor->violations().front().what;
}

TEST(SafetyMonitor, AMovingVehicleHoldsBothEnds) {
  Scene s("....\n");
  s.world.enter(VehicleId{1}, {1, 0});
  s.world.enter(VehicleId{2}, {0, 0});
  s.move(1, Direction::East);  // still leaving (1,0)
  s.move(2, Direction::East);  // enters (1,0) too early
  EXPECT_EQ(s.monitor->collisions(), 1U);
  EXPECT_EQ(s.monitor->violations()[0].cell, (Position{1, 0}));
  EXPECT_EQ(s.monitor->violations()[0].vehicle, VehicleId{2});
}

TEST(SafetyMonitor, HeadOnSwapAndSharedTargetCollide) {
  Scene swap("..\n");
  swap.world.enter(VehicleId{1}, {0, 0});
  swap.world.enter(VehicleId{2}, {1, 0});
  swap.move(1, Direction::East);
  swap.move(2, Direction::West);
  EXPECT_EQ(swap.monitor->collisions(), 2U);  // each enters the other's cell

  Scene meet("...\n");
  meet.world.enter(VehicleId{1}, {0, 0});
  meet.world.enter(VehicleId{2}, {2, 0});
  meet.move(1, Direction::East);
  meet.move(2, Direction::West);
  EXPECT_EQ(meet.monitor->collisions(), 1U);
  EXPECT_EQ(meet.monitor->violations()[0].cell, (Position{1, 0}));

  Scene drop("..\n");
  drop.world.enter(VehicleId{1}, {0, 0});
  drop.world.enter(VehicleId{2}, {0, 0});
  EXPECT_EQ(drop.monitor->collisions(), 1U);
}

TEST(SafetyMonitor, IllegalMovesAreCaught) {
  Scene s(".@>.\n....\n");
  s.world.enter(VehicleId{1}, {0, 0});
  s.move(1, Direction::East);  // into a blocked slot
  s.settle();
  s.world.enter(VehicleId{2}, {2, 0});
  s.move(2, Direction::South);  // against the one-way cell's only exit (east)
  s.settle();
  s.world.enter(VehicleId{3}, {3, 1});
  s.move(3, Direction::East);  // off the grid
  EXPECT_EQ(s.monitor->illegal_moves(), 3U);
  EXPECT_EQ(s.monitor->collisions(), 0U);
}

TEST(SafetyMonitor, MovingIntoAFailedCellIsCaught) {
  std::vector<Position> failed{{2, 0}};
  FloorTruth floor;
  floor.has_cell = [](Position p) { return p.x >= 0 && p.x < 4 && p.y == 0; };
  floor.is_failed = [&failed](Position p) { return std::find(failed.begin(), failed.end(), p) != failed.end(); };
  Scene s("....\n", floor);
  s.world.enter(VehicleId{1}, {1, 0});
  s.move(1, Direction::East);
  EXPECT_EQ(s.monitor->count(SafetyViolation::Kind::IntoFailedCell), 1U);
  s.settle();
  failed.clear();  // recovered: moving on is fine
  s.move(1, Direction::East);
  s.settle();
  EXPECT_EQ(s.monitor->violations().size(), 1U);
  EXPECT_NE(s.monitor->violations()[0].what.find("failed"), std::string::npos);
  // A cell that fails while a vehicle is on its way in is seen on arrival: a
  // fault of the floor, recorded apart, not an illegal move.
  s.move(1, Direction::West);
  failed = {{2, 0}};
  s.settle();
  EXPECT_EQ(s.monitor->violations().size(), 1U);
  EXPECT_EQ(s.monitor->illegal_moves(), 1U);
  ASSERT_EQ(s.monitor->faults().size(), 1U);
  EXPECT_EQ(s.monitor->failed_during_move(), 1U);
  EXPECT_EQ(s.monitor->count(SafetyViolation::Kind::FailedDuringMove), 1U);
  EXPECT_EQ(s.monitor->faults()[0].kind, SafetyViolation::Kind::FailedDuringMove);
  EXPECT_EQ(s.monitor->faults()[0].cell, (Position{2, 0}));
  EXPECT_NE(s.monitor->faults()[0].what.find("failed during the move"), std::string::npos);
  // One that starts into a failed cell is still illegal, and reported once.
  failed = {{1, 0}};
  s.move(1, Direction::West);
  s.settle();
  EXPECT_EQ(s.monitor->illegal_moves(), 2U);
  EXPECT_EQ(s.monitor->failed_during_move(), 1U);
}

TEST(SafetyMonitor, VehiclesDrivenOffDifferentEdgesDoNotCollide) {
  Scene s("..\n");
  s.world.enter(VehicleId{1}, {0, 0});
  s.world.enter(VehicleId{2}, {1, 0});
  s.move(1, Direction::West);
  s.move(2, Direction::East);
  EXPECT_EQ(s.monitor->illegal_moves(), 2U);
  EXPECT_EQ(s.monitor->collisions(), 0U);
  EXPECT_TRUE(s.monitor->held({-1, 0}));
  EXPECT_FALSE(s.monitor->held({-1, 5}));
}

}  // namespace
}  // namespace afada
