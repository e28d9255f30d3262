// A timeline rebuilt from a run's moves alone (the rows of moves.csv), for tests
// that check safety without trusting the protocol's bookkeeping or the monitors.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <vector>

#include "sim/traffic_run.hpp"

namespace afada::testing {

inline constexpr double kForever = 1e18;

// An independent check of moves.csv's rows alone: rebuild who holds which cell
// over time (a moving vehicle holds both ends) and count overlaps.
inline std::size_t overlaps_from_moves(const std::vector<MoveRecord>& moves) {
  struct Interval {
    double from, to;
    std::uint32_t vehicle;
  };
  std::map<Position, std::vector<Interval>> held;
  std::map<std::uint32_t, std::pair<Position, double>> standing;  // since when
  // Rows end in order; a row is a move that started at t_depart.
  for (const MoveRecord& m : moves) {
    const std::uint32_t v = m.vehicle.value;
    if (!m.from) {  // entry
      standing[v] = {*m.to, m.t_arrive_s};
      continue;
    }
    const auto [at, since] = standing.at(v);
    EXPECT_EQ(at, *m.from) << "a move starts where the vehicle is";
    // A move still under way at the end holds both its cells to the end.
    const double until = m.under_way ? kForever : m.t_arrive_s;
    held[at].push_back({since, until, v});
    if (!m.to) {
      standing.erase(v);
      continue;
    }
    held[*m.to].push_back({m.t_depart_s, until, v});
    if (m.under_way) {  // both its cells are held to the end already
      standing.erase(v);
      continue;
    }
    standing[v] = {*m.to, m.t_arrive_s};
  }
  for (const auto& [v, s] : standing) held[s.first].push_back({s.second, kForever, v});
  std::size_t overlaps = 0;
  for (auto& [cell, list] : held) {
    std::sort(list.begin(), list.end(), [](const Interval& a, const Interval& b) { return a.from < b.from; });
    for (std::size_t i = 1; i < list.size(); ++i) {
      // The same instant may end one hold and start the next.
      if (list[i].from < list[i - 1].to && list[i].vehicle != list[i - 1].vehicle) ++overlaps;
    }
  }
  return overlaps;
}

}  // namespace afada::testing
