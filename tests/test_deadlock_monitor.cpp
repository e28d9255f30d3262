// DeadlockMonitor: knots of the wait-for graph (from wants and physical holders),
// their duration and openness, and stalls.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "core/rng.hpp"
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

// The monitor judges only what changed; a brute-force search of the whole graph at
// every instant (the test's own: transitive closure over a few vehicles) must find
// the same knots, from the same instants to the same instants. Random vehicles on a
// 4x4 floor want neighbouring cells, move into free ones (and now and then into a
// held one, as under a broken protocol), leave and come back.
TEST(DeadlockMonitor, KnotsMatchABruteForceSearchOfTheWholeGraph) {
  constexpr int kSide = 4;
  constexpr std::size_t kVehicles = 13;
  std::size_t knots_seen = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    EventQueue q;
    DeadlockMonitor monitor(q, {0.0, 300.0});  // T_dl 0: every knot counts
    Rng rng(seed);
    struct Model {
      std::optional<Position> at, to;  // where it is; where it moves to
      std::vector<Position> wants;
    };
    std::vector<Model> m(kVehicles);
    const auto holds = [&m](Position p, std::size_t not_this) {
      std::vector<std::size_t> out;
      for (std::size_t i = 0; i < m.size(); ++i) {
        if (i != not_this && (m[i].at == p || m[i].to == p)) out.push_back(i);
      }
      return out;
    };
    // Brute force: v -> w when w holds a cell v wants; blocked when v waits and every
    // wanted cell is held; caught when everything it reaches is blocked; a knot is a
    // caught vehicle's reach when everything in it reaches it back.
    const auto knots_now = [&]() {
      const std::size_t n = m.size();
      std::vector<std::vector<bool>> reach(n, std::vector<bool>(n, false));
      std::vector<bool> blocked(n, false);
      for (std::size_t v = 0; v < n; ++v) {
        if (!m[v].at || m[v].wants.empty()) continue;
        blocked[v] = true;
        for (const Position& c : m[v].wants) {
          const auto hs = holds(c, v);
          if (hs.empty()) blocked[v] = false;
          for (std::size_t w : hs) reach[v][w] = true;
        }
      }
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t j = 0; j < n; ++j) {
            if (reach[i][k] && reach[k][j]) reach[i][j] = true;
          }
        }
      }
      std::set<std::vector<VehicleId>> out;
      for (std::size_t v = 0; v < n; ++v) {
        bool caught = blocked[v];
        bool knot = true;
        std::vector<VehicleId> members{VehicleId{static_cast<std::uint32_t>(v)}};
        for (std::size_t w = 0; w < n && caught; ++w) {
          if (!reach[v][w] || w == v) continue;
          caught = blocked[w];
          knot = knot && reach[w][v];
          members.push_back(VehicleId{static_cast<std::uint32_t>(w)});
        }
        if (caught && knot && reach[v][v]) {
          std::sort(members.begin(), members.end());
          out.insert(members);
        }
      }
      return out;
    };
    std::map<std::vector<VehicleId>, double> standing;
    std::vector<std::tuple<std::vector<VehicleId>, double, std::optional<double>>> expected;
    for (int t = 1; t <= 300; ++t) {
      q.run_until(from_seconds(t));
      for (int k = 0; k < 4; ++k) {
        const std::size_t v = rng.below(kVehicles);
        Model& x = m[v];
        const VehicleId id{static_cast<std::uint32_t>(v)};
        if (!x.at) {  // outside: comes in on a free cell
          const Position p{static_cast<int>(rng.below(kSide)), static_cast<int>(rng.below(kSide))};
          if (holds(p, v).empty()) {
            x.at = p;
            monitor.on_enter(id, p);
          }
          continue;
        }
        if (x.to) {  // arrives
          monitor.on_arrive(id, *x.at, *x.to);
          x.at = x.to;
          x.to.reset();
          continue;
        }
        const Direction d = kDirections[rng.below(4)];
        const Position p = step(*x.at, d);
        if (p.x < 0 || p.y < 0 || p.x >= kSide || p.y >= kSide) continue;
        if (rng.bernoulli(0.03)) {
          monitor.on_leave(id, *x.at);
          x = Model{};
        } else if ((holds(p, v).empty() || rng.bernoulli(0.1)) && rng.bernoulli(0.3)) {  // a collision at times
          monitor.on_depart(id, *x.at, p);
          x.to = p;
          x.wants.clear();
        } else if (rng.bernoulli(0.05)) {
          monitor.set_wanted(id, std::nullopt);
          x.wants.clear();
        } else {
          monitor.set_wanted(id, p);
          if (std::find(x.wants.begin(), x.wants.end(), p) == x.wants.end()) x.wants.push_back(p);
        }
      }
      const auto now = knots_now();
      for (auto it = standing.begin(); it != standing.end();) {
        if (now.count(it->first) != 0) {
          ++it;
          continue;
        }
        expected.emplace_back(it->first, it->second, static_cast<double>(t));
        it = standing.erase(it);
      }
      for (const auto& k : now) standing.emplace(k, static_cast<double>(t));
    }
    for (const auto& [k, since] : standing) expected.emplace_back(k, since, std::nullopt);
    std::vector<std::tuple<std::vector<VehicleId>, double, std::optional<double>>> got;
    for (const DeadlockRecord& d : monitor.deadlocks()) got.emplace_back(d.vehicles, d.start_s, d.end_s);
    std::sort(expected.begin(), expected.end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, expected) << "seed " << seed;
    knots_seen += got.size();
  }
  EXPECT_GT(knots_seen, 100U) << knots_seen;  // the floor is crowded enough to knot often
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
