// FailureProcess: the paper's stochastic cell failures, reproducible from the seed
// and the same for any two runs whatever their vehicles do.
#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "cells/cell_network.hpp"
#include "worlds/failure_process.hpp"

namespace afada {
namespace {

std::vector<Position> row(int n) {
  std::vector<Position> cells;
  for (int x = 0; x < n; ++x) cells.push_back({x, 0});
  return cells;
}

std::vector<FailureEvent> run(const FailureParams& p, int cells, double until_s,
                              const std::function<bool(Position)>& occupied) {
  EventQueue q;
  FailureProcess f(q, row(cells), p, occupied, [](Position, bool) {});
  f.start();
  q.run_until(from_seconds(until_s));
  return f.history();
}

TEST(FailureProcess, AVehicleMasksFailuresButShiftsNoOtherDraw) {
  const FailureParams p{0.05, 0.1, 1.0, 7};
  const auto free = run(p, 10, 2000, [](Position) { return false; });
  const auto parked = run(p, 10, 2000, [](Position c) { return c == Position{4, 0}; });
  auto without_cell4 = [](std::vector<FailureEvent> h) {
    h.erase(std::remove_if(h.begin(), h.end(),
                           [](const FailureEvent& e) {
                             return e.cell == Position{4, 0};
                           }),
            h.end());
    return h;
  };
  ASSERT_GT(free.size(), 100U);
  const auto a = without_cell4(free);
  const auto b = without_cell4(parked);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_s, b[i].t_s);
    EXPECT_EQ(a[i].cell, b[i].cell);
    EXPECT_EQ(a[i].failed, b[i].failed);
  }
  EXPECT_EQ(parked.size(), b.size());  // the parked-on cell never failed
}

TEST(FailureProcess, SameSeedSameHistoryOtherSeedOther) {
  const auto a = run({0.05, 0.1, 1.0, 3}, 8, 500, [](Position) { return false; });
  const auto b = run({0.05, 0.1, 1.0, 3}, 8, 500, [](Position) { return false; });
  const auto c = run({0.05, 0.1, 1.0, 4}, 8, 500, [](Position) { return false; });
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].t_s, b[i].t_s);
  bool differ = a.size() != c.size();
  for (std::size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].t_s != c[i].t_s || a[i].cell != c[i].cell;
  EXPECT_TRUE(differ);
}

TEST(FailureProcess, EdgeProbabilities) {
  EXPECT_TRUE(run({0.0, 1.0, 1.0, 1}, 5, 100, [](Position) { return false; }).empty());
  const auto all = run({1.0, 0.0, 1.0, 1}, 5, 100, [](Position c) { return c.x == 2; });
  ASSERT_EQ(all.size(), 4U);  // every free cell fails at t = 1 s and stays failed
  for (const FailureEvent& e : all) {
    EXPECT_EQ(e.t_s, 1.0);
    EXPECT_TRUE(e.failed);
    EXPECT_NE(e.cell.x, 2);
  }
  const auto flip = run({1.0, 1.0, 1.0, 1}, 1, 4.5, [](Position) { return false; });
  ASSERT_EQ(flip.size(), 4U);  // fail, recover, fail, recover
  for (std::size_t i = 0; i < flip.size(); ++i) EXPECT_EQ(flip[i].failed, i % 2 == 0);
  EventQueue q;
  EXPECT_THROW(FailureProcess(q, row(1), {1.5, 0.0, 1.0, 1}, {}, {}), std::invalid_argument);
  EXPECT_THROW(FailureProcess(q, {{0, 0}, {0, 0}}, {0.1, 0.1, 1.0, 1}, {}, {}), std::invalid_argument);
}

TEST(FailureProcess, TheFailedShareSettlesAtPOverPPlusQ) {
  const FailureParams p{0.1, 0.3, 1.0, 11};
  EventQueue q;
  FailureProcess f(
      q, row(50), p, [](Position) { return false; }, [](Position, bool) {});
  f.start();
  double sum = 0;
  int samples = 0;
  for (int t = 1; t <= 4000; ++t) {
    q.run_until(from_seconds(t + 0.5));
    if (t > 100) {
      sum += static_cast<double>(f.failed_count()) / 50.0;
      ++samples;
    }
  }
  EXPECT_NEAR(sum / samples, 0.1 / (0.1 + 0.3), 0.02);
}

TEST(FailureProcess, DrivesCellCrashesOnTheFloor) {
  const GridMap map = GridMap::open_grid(4, 1);
  EventQueue q;
  CellNetwork net(map, {}, q);
  net.boot();
  FailureProcess f(
      q, row(4), {0.5, 0.5, 1.0, 2}, [](Position) { return false; },
      [&](Position c, bool failed) { failed ? net.crash_cell(c) : net.recover_cell(c); });
  f.start();
  for (int t = 1; t <= 60; ++t) {
    q.run_until(from_seconds(t));
    for (Position c : row(4)) EXPECT_EQ(net.is_crashed(map.id_of(c)), f.is_failed(c)) << "t " << t;
  }
  EXPECT_FALSE(f.history().empty());
}

// A cell the script let go of neither fails nor recovers until it is taken back,
// correct; the other cells' draws are the same as without it.
TEST(FailureProcess, AReleasedCellIsLeftAloneAndTheOthersDrawAsBefore) {
  const FailureParams p{0.3, 0.3, 1.0, 5};
  EventQueue q0, q1;
  FailureProcess alone(
      q0, row(4), p, [](Position) { return false; }, [](Position, bool) {});
  FailureProcess f(
      q1, row(4), p, [](Position) { return false; }, [](Position, bool) {});
  alone.start();
  f.start();
  EXPECT_FALSE(f.release({9, 9}));  // not drawn for
  bool was_failed = false;
  for (int t = 1; t <= 40 && !was_failed; ++t) {
    q1.run_until(from_seconds(t + 0.5));
    was_failed = f.is_failed({1, 0});
  }
  ASSERT_TRUE(was_failed);
  const double released_at = to_seconds(q1.now());
  EXPECT_TRUE(f.release({1, 0}));  // it had failed it
  EXPECT_FALSE(f.is_failed({1, 0}));
  EXPECT_FALSE(f.in_hand({1, 0}));
  EXPECT_FALSE(f.release({1, 0}));  // let go of already
  q1.run_until(from_seconds(released_at + 50));
  EXPECT_FALSE(f.is_failed({1, 0}));
  f.take_back({1, 0});
  EXPECT_TRUE(f.in_hand({1, 0}));
  q0.run_until(from_seconds(released_at + 100));
  q1.run_until(from_seconds(released_at + 100));
  std::size_t while_out = 0, after = 0;
  for (const FailureEvent& e : f.history()) {
    if (e.cell == Position{1, 0} && e.t_s > released_at && e.t_s < released_at + 50) ++while_out;
    if (e.cell == Position{1, 0} && e.t_s > released_at + 50) ++after;
  }
  EXPECT_EQ(while_out, 0U);
  EXPECT_GT(after, 0U);
  auto others = [](const std::vector<FailureEvent>& h) {
    std::vector<std::tuple<double, int, bool>> out;
    for (const FailureEvent& e : h) {
      if (e.cell.x != 1) out.emplace_back(e.t_s, e.cell.x, e.failed);
    }
    return out;
  };
  EXPECT_EQ(others(f.history()), others(alone.history()));
}

}  // namespace
}  // namespace afada
