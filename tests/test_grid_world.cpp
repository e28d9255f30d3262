// GridWorld: the physics of the built-in backend (timing, poses, observers, misuse).
#include <gtest/gtest.h>

#include "worlds/grid_world.hpp"

namespace afada {
namespace {

struct Recorder final : WorldObserver {
  std::vector<std::string> log;
  const EventQueue* q = nullptr;
  std::string at() const { return std::to_string(q->now().count()) + " "; }
  void on_enter(VehicleId v, Position p) override { log.push_back(at() + "enter " + to_string(v) + to_string(p)); }
  void on_depart(VehicleId v, Position a, Position b) override {
    log.push_back(at() + "depart " + to_string(v) + to_string(a) + to_string(b));
  }
  void on_arrive(VehicleId v, Position a, Position b) override {
    log.push_back(at() + "arrive " + to_string(v) + to_string(a) + to_string(b));
  }
  void on_leave(VehicleId v, Position p) override { log.push_back(at() + "leave " + to_string(v) + to_string(p)); }
};

TEST(GridWorld, AMoveTakesTheMoveDurationAndShowsBothEndsMeanwhile) {
  EventQueue q;
  GridWorld w(q, {2.5, 0.0, 1, {}});
  Recorder r;
  r.q = &q;
  w.add_observer(r);
  w.enter(VehicleId{3}, {1, 1});
  w.start_move(VehicleId{3}, Direction::East);
  ASSERT_TRUE(w.pose(VehicleId{3})->moving());
  EXPECT_EQ(w.pose(VehicleId{3})->at, (Position{1, 1}));
  EXPECT_EQ(*w.pose(VehicleId{3})->to, (Position{2, 1}));
  q.run_until(from_seconds(2.4));
  EXPECT_TRUE(w.pose(VehicleId{3})->moving());
  q.run_until(from_seconds(2.5));
  EXPECT_FALSE(w.pose(VehicleId{3})->moving());
  EXPECT_EQ(w.pose(VehicleId{3})->at, (Position{2, 1}));
  w.leave(VehicleId{3});
  EXPECT_FALSE(w.pose(VehicleId{3}).has_value());
  EXPECT_EQ(r.log, (std::vector<std::string>{"0 enter v3(1,1)", "0 depart v3(1,1)(2,1)", "2500000 arrive v3(1,1)(2,1)",
                                             "2500000 leave v3(2,1)"}));
  EXPECT_EQ(w.vehicle_count(), 0U);
  EXPECT_EQ(w.moves_started(), 1U);
}

TEST(GridWorld, JitterStaysInItsBoundsAndFollowsTheSeed) {
  auto durations = [](std::uint64_t seed) {
    EventQueue q;
    GridWorld w(q, {1.0, 0.5, seed, {}});
    std::vector<std::int64_t> out;
    w.enter(VehicleId{0}, {0, 0});
    for (int i = 0; i < 200; ++i) {
      const SimTime start = q.now();
      w.start_move(VehicleId{0}, i % 2 == 0 ? Direction::East : Direction::West);
      while (w.pose(VehicleId{0})->moving()) q.run_next();
      out.push_back((q.now() - start).count());
    }
    return out;
  };
  const auto a = durations(4);
  for (auto us : a) {
    EXPECT_GE(us, 1'000'000);
    EXPECT_LE(us, 1'500'000);
  }
  EXPECT_NE(*std::min_element(a.begin(), a.end()), *std::max_element(a.begin(), a.end()));
  EXPECT_EQ(a, durations(4));
  EXPECT_NE(a, durations(5));
}

TEST(GridWorld, MovesCanTakeADurationPerCell) {
  EventQueue q;
  GridWorldParams p;
  p.duration_of = [](Position, Position to) { return to.x == 2 ? 4.0 : 1.0; };  // (2,0) is slow to enter
  GridWorld w(q, p);
  w.enter(VehicleId{0}, {0, 0});
  w.start_move(VehicleId{0}, Direction::East);
  q.run_until(from_seconds(1.0));
  EXPECT_FALSE(w.pose(VehicleId{0})->moving());
  w.start_move(VehicleId{0}, Direction::East);
  q.run_until(from_seconds(4.9));
  EXPECT_TRUE(w.pose(VehicleId{0})->moving());
  q.run_until(from_seconds(5.0));
  EXPECT_EQ(w.pose(VehicleId{0})->at, (Position{2, 0}));
}

TEST(GridWorld, MisuseIsRefused) {
  EventQueue q;
  GridWorld w(q, {});
  EXPECT_THROW(w.start_move(VehicleId{0}, Direction::North), std::logic_error);
  w.enter(VehicleId{0}, {0, 0});
  EXPECT_THROW(w.enter(VehicleId{0}, {1, 0}), std::logic_error);
  w.start_move(VehicleId{0}, Direction::South);
  EXPECT_THROW(w.start_move(VehicleId{0}, Direction::South), std::logic_error);
  EXPECT_THROW(w.leave(VehicleId{0}), std::logic_error);
  EXPECT_THROW(GridWorld(q, {0.0, 0.0, 1, {}}), std::invalid_argument);
}

TEST(GridWorld, AVehicleThatLeftAndCameBackIsNotMovedByItsOldArrival) {
  EventQueue q;
  GridWorld w(q, {1.0, 0.0, 1, {}});
  w.enter(VehicleId{1}, {0, 0});
  w.start_move(VehicleId{1}, Direction::East);
  q.run_until(from_seconds(1.0));
  w.leave(VehicleId{1});
  w.enter(VehicleId{1}, {5, 5});
  q.run_until(from_seconds(10.0));
  EXPECT_EQ(w.pose(VehicleId{1})->at, (Position{5, 5}));
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// An observer that acts inside its callback (moves another vehicle on hearing an
// arrival): every observer must still hear the arrival before the new departure.
struct Reactor final : WorldObserver {
  World* world = nullptr;
  void on_arrive(VehicleId v, Position, Position) override {
    if (v == VehicleId{1}) world->start_move(VehicleId{2}, Direction::East);
  }
};

TEST(GridWorld, EveryObserverHearsAnEventBeforeTheNext) {
  EventQueue q;
  GridWorld w(q, {1.0, 0.0, 1, {}});
  Reactor reactor;
  reactor.world = &w;
  Recorder after;  // registered after the reactor
  after.q = &q;
  w.add_observer(reactor);
  w.add_observer(after);
  w.enter(VehicleId{1}, {1, 0});
  w.enter(VehicleId{2}, {0, 0});
  w.start_move(VehicleId{1}, Direction::East);
  q.run_until(from_seconds(1.0));
  ASSERT_EQ(after.log.size(), 5U);
  EXPECT_EQ(after.log[3], "1000000 arrive v1(1,0)(2,0)");
  EXPECT_EQ(after.log[4], "1000000 depart v2(0,0)(1,0)");
  w.remove_observer(after);
  q.run_until(from_seconds(2.0));
  EXPECT_EQ(after.log.size(), 5U);  // v2's arrival went unheard by the removed observer
}

}  // namespace
}  // namespace afada
