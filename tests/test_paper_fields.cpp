// The paper's §V evaluation fields (networks/simple-loop.map, two-bridge.map,
// two-loop.map; docs/paper-fields.md): targets s and g, the may-fail cells, the
// failure-free optimal steps of the round trips, a detour for every single failed
// cell and the pairs of failed cells that disconnect s from g. Checked with a BFS
// written here over GridMap::move_allowed, not with the project's routing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <deque>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/grid_map.hpp"

namespace afada {
namespace {

using Pair = std::pair<Position, Position>;

bool same(Position a, Position b) { return a.x == b.x && a.y == b.y; }

struct Field {
  const char* file;
  std::size_t cells;
  int round_trips;
  int s_to_g;                       // failure-free shortest s -> g, moves
  int g_to_s;                       // failure-free shortest g -> s, moves
  int optimal_steps;                // round_trips x (s_to_g + g_to_s)
  int worst_single_failure_steps;   // the round trips with the worst one may-fail cell failed throughout
  std::vector<Position> may_fail;   // in reading order (row by row)
  std::vector<Pair> disconnecting;  // every pair of may-fail cells whose failure cuts s from g
  bool never_disconnected;          // s and g stay connected with all may-fail cells failed
  // No may-fail cell borders s or g: a robot that sees only adjacent cells steps
  // towards a failed one before it sees it (§V: "moves approaching failed cells
  // result in unnecessary steps"). The revisited fields; not today's simple-loop
  // and two-bridge.
  bool approach_costs = false;
};

void PrintTo(const Field& f, std::ostream* os) { *os << f.file; }

const std::string kNetworks = std::string(AFADA_SOURCE_DIR) + "/networks/";

// Shortest moves from `from` to `to` over the map's cells minus `failed`, or
// nullopt when unreachable.
std::optional<int> distance(const GridMap& m, Position from, Position to, const std::vector<Position>& failed) {
  std::vector<bool> gone(m.slot_count(), false);
  for (Position p : failed) gone[m.id_of(p).value] = true;
  auto present = [&](Position p) { return m.has_cell(p) && !gone[m.id_of(p).value]; };
  if (!present(from) || !present(to)) return std::nullopt;
  std::vector<int> dist(m.slot_count(), -1);
  dist[m.id_of(from).value] = 0;
  std::deque<Position> q{from};
  while (!q.empty()) {
    const Position p = q.front();
    q.pop_front();
    if (same(p, to)) return dist[m.id_of(p).value];
    for (Direction d : kDirections) {
      const Position n = step(p, d);
      if (!present(n) || !GridMap::move_allowed(m.at(p), m.at(n), d)) continue;
      int& dn = dist[m.id_of(n).value];
      if (dn < 0) {
        dn = dist[m.id_of(p).value] + 1;
        q.push_back(n);
      }
    }
  }
  return std::nullopt;
}

bool connected(const GridMap& m, Position s, Position g, const std::vector<Position>& failed) {
  return distance(m, s, g, failed).has_value() && distance(m, g, s, failed).has_value();
}

class PaperFields : public ::testing::TestWithParam<Field> {
 protected:
  void SetUp() override {
    map_ = GridMap::read(kNetworks + GetParam().file);
    ASSERT_TRUE(map_.named("s").has_value());
    ASSERT_TRUE(map_.named("g").has_value());
    s_ = *map_.named("s");
    g_ = *map_.named("g");
  }
  std::vector<Position> may_fail() const {
    std::vector<Position> out;
    for (int y = 0; y < map_.height(); ++y)
      for (int x = 0; x < map_.width(); ++x)
        if (map_.has_cell({x, y}) && map_.at({x, y}).may_fail) out.push_back({x, y});
    return out;
  }
  GridMap map_;
  Position s_{};
  Position g_{};
};

TEST_P(PaperFields, TargetsAndMayFailCells) {
  const Field& f = GetParam();
  EXPECT_EQ(map_.format(), GridMap::Format::Afada);
  EXPECT_EQ(map_.cell_count(), f.cells);
  EXPECT_TRUE(map_.has_cell(s_));
  EXPECT_TRUE(map_.has_cell(g_));
  EXPECT_FALSE(same(s_, g_));
  EXPECT_FALSE(map_.at(s_).may_fail);
  EXPECT_FALSE(map_.at(g_).may_fail);
  const std::vector<Position> mf = may_fail();
  ASSERT_EQ(mf.size(), f.may_fail.size());
  for (std::size_t i = 0; i < mf.size(); ++i) EXPECT_TRUE(same(mf[i], f.may_fail[i])) << to_string(mf[i]);
}

TEST_P(PaperFields, FailureFreeOptimalSteps) {
  const Field& f = GetParam();
  EXPECT_EQ(distance(map_, s_, g_, {}), f.s_to_g);
  EXPECT_EQ(distance(map_, g_, s_, {}), f.g_to_s);
  EXPECT_EQ(f.round_trips * (f.s_to_g + f.g_to_s), f.optimal_steps);
}

TEST_P(PaperFields, EverySingleFailureLeavesADetour) {
  const Field& f = GetParam();
  int worst = 0;
  for (Position p : may_fail()) {
    const auto there = distance(map_, s_, g_, {p});
    const auto back = distance(map_, g_, s_, {p});
    ASSERT_TRUE(there.has_value() && back.has_value()) << "failed " << to_string(p);
    worst = std::max(worst, f.round_trips * (*there + *back));
  }
  EXPECT_EQ(worst, f.worst_single_failure_steps);
}

TEST_P(PaperFields, DisconnectingPairs) {
  const Field& f = GetParam();
  const std::vector<Position> mf = may_fail();
  std::vector<Pair> found;
  for (std::size_t i = 0; i < mf.size(); ++i)
    for (std::size_t j = i + 1; j < mf.size(); ++j)
      if (!connected(map_, s_, g_, {mf[i], mf[j]})) found.emplace_back(mf[i], mf[j]);
  ASSERT_EQ(found.size(), f.disconnecting.size());
  for (std::size_t k = 0; k < found.size(); ++k) {
    EXPECT_TRUE(same(found[k].first, f.disconnecting[k].first) && same(found[k].second, f.disconnecting[k].second))
        << to_string(found[k].first) << " " << to_string(found[k].second);
  }
  EXPECT_EQ(connected(map_, s_, g_, mf), f.never_disconnected);
}

TEST_P(PaperFields, MayFailCellsBorderATargetOnlyInTodaysFields) {
  const Field& f = GetParam();
  bool borders = false;
  for (Position p : may_fail()) {
    borders = borders || *distance(map_, s_, p, {}) < 2 || *distance(map_, g_, p, {}) < 2;
  }
  EXPECT_EQ(!borders, f.approach_costs);
}

INSTANTIATE_TEST_SUITE_P(
    Paper, PaperFields,
    ::testing::Values(
        Field{"simple-loop.map", 10, 3, 4, 4, 24, 36, {{1, 0}, {3, 0}}, {}, true},
        Field{"two-bridge.map", 14, 3, 6, 6, 36, 36, {{2, 0}, {1, 1}, {3, 1}, {2, 2}}, {{{2, 0}, {2, 2}}}, false},
        Field{"two-loop.map",
              15,
              2,
              8,
              8,
              32,
              32,
              {{2, 0}, {0, 2}, {4, 2}, {2, 4}},
              {{{2, 0}, {0, 2}}, {{4, 2}, {2, 4}}},
              false,
              true},
        Field{"simple-loop-revisited.map", 10, 3, 4, 4, 24, 36, {{2, 0}}, {}, true, true},
        Field{"two-bridge-revisited.map", 12, 3, 6, 6, 36, 36, {{2, 0}, {2, 2}}, {{{2, 0}, {2, 2}}}, false, true}),
    [](const ::testing::TestParamInfo<Field>& param_info) {
      std::string n;
      for (const char* c = param_info.param.file; *c != '.'; ++c)
        if (*c != '-') n += *c;
      return n;
    });

}  // namespace
}  // namespace afada
