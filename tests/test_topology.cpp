// Topology: the move graph over the present cells, its size figures, BFS distances
// and diameter, checked against hand counts and an independent BFS over can_move.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/graph/graph_traits.hpp>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "core/topology.hpp"

namespace afada {
namespace {

GridMap afada_map(const std::vector<std::string>& rows, const std::string& directives = "") {
  std::string s =
      "type afada\nheight " + std::to_string(rows.size()) + "\nwidth " + std::to_string(rows[0].size()) + "\nmap\n";
  for (const std::string& r : rows) s += r + "\n";
  return GridMap::parse(s + directives, "test.map");
}

CellId id(const GridMap& m, int x, int y) { return m.id_of({x, y}); }

bool has_edge(const Topology& t, const GridMap& m, Position a, Position b) {
  const std::int64_t u = t.vertex_of(m.id_of(a));
  const std::int64_t v = t.vertex_of(m.id_of(b));
  if (u < 0 || v < 0) return false;
  return boost::edge(static_cast<std::size_t>(u), static_cast<std::size_t>(v), t.graph()).second;
}

// Independent BFS over GridMap::can_move (map cells only), by slot.
std::vector<std::int32_t> reference_bfs(const GridMap& m, Position source) {
  std::vector<std::int32_t> dist(m.slot_count(), -1);
  if (!m.has_cell(source)) return dist;
  std::deque<Position> q{source};
  dist[m.id_of(source).value] = 0;
  while (!q.empty()) {
    const Position p = q.front();
    q.pop_front();
    for (Direction d : kDirections) {
      const Position n = step(p, d);
      if (!m.can_move(p, d)) continue;
      auto& dn = dist[m.id_of(n).value];
      if (dn < 0) {
        dn = dist[m.id_of(p).value] + 1;
        q.push_back(n);
      }
    }
  }
  return dist;
}

// Expected distances given row by row; -1 for none.
std::vector<std::int32_t> grid_of(const std::vector<std::vector<std::int32_t>>& rows) {
  std::vector<std::int32_t> out;
  for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
  return out;
}

TEST(Topology, OpenThreeByThree) {
  const GridMap m = GridMap::open_grid(3, 3);
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 9U);
  EXPECT_EQ(t.link_count(), 12U);
  EXPECT_EQ(t.move_count(), 24U);
  EXPECT_EQ(boost::num_vertices(t.graph()), 9U);
  EXPECT_EQ(t.diameter(), 4);
  const MapStats s = t.stats();
  EXPECT_EQ(s.cells, 9U);
  EXPECT_EQ(s.links, 12U);
  EXPECT_EQ(s.moves, 24U);
  EXPECT_EQ(s.diameter, 4);
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), grid_of({{0, 1, 2}, {1, 2, 3}, {2, 3, 4}}));
  EXPECT_EQ(t.distances_from(id(m, 1, 1)), grid_of({{2, 1, 2}, {1, 0, 1}, {2, 1, 2}}));
}

TEST(Topology, VertexAndCellIndexAgree) {
  const GridMap m = afada_map({".@.", "..@"});
  const Topology t(m);
  ASSERT_EQ(t.vertex_count(), 4U);
  EXPECT_EQ(t.vertex_of(id(m, 1, 0)), -1);
  EXPECT_EQ(t.vertex_of(id(m, 2, 1)), -1);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const std::int64_t v = t.vertex_of(id(m, x, y));
      if (!m.has_cell({x, y})) continue;
      ASSERT_GE(v, 0);
      EXPECT_EQ(t.cell_of(static_cast<std::size_t>(v)), id(m, x, y));
    }
  }
}

TEST(Topology, SingleCellAndEmpty) {
  const Topology one(GridMap::open_grid(1, 1));
  EXPECT_EQ(one.vertex_count(), 1U);
  EXPECT_EQ(one.link_count(), 0U);
  EXPECT_EQ(one.move_count(), 0U);
  EXPECT_EQ(one.diameter(), 0);
  EXPECT_EQ(one.distances_from(CellId{0}), std::vector<std::int32_t>{0});

  const GridMap m = GridMap::open_grid(2, 2);
  const Topology none(m, std::vector<bool>(4, false));
  EXPECT_EQ(none.vertex_count(), 0U);
  EXPECT_EQ(none.link_count(), 0U);
  EXPECT_EQ(none.move_count(), 0U);
  EXPECT_EQ(none.diameter(), 0);
  EXPECT_EQ(none.distances_from(CellId{0}), std::vector<std::int32_t>(4, -1));
}

TEST(Topology, RingAroundABlock) {
  const GridMap m = afada_map({"...", ".@.", "..."});
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 8U);
  EXPECT_EQ(t.link_count(), 8U);
  EXPECT_EQ(t.move_count(), 16U);
  EXPECT_EQ(t.diameter(), 4);
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), grid_of({{0, 1, 2}, {1, -1, 3}, {2, 3, 4}}));
}

TEST(Topology, WallSplitsTheGraph) {
  const GridMap m = afada_map({"..@..", "..@.."});
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 8U);
  EXPECT_EQ(t.link_count(), 8U);  // two 2x2 blocks of 4 links each
  EXPECT_EQ(t.move_count(), 16U);
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), grid_of({{0, 1, -1, -1, -1}, {1, 2, -1, -1, -1}}));
  EXPECT_EQ(t.diameter(), 2);  // the largest finite distance
}

TEST(Topology, OneWayEdgesAreDirected) {
  // ">>." : (0)->(1), (1)->(2), (2)->(1); not (1)->(0).
  const GridMap m = afada_map({">>."});
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 3U);
  EXPECT_EQ(t.link_count(), 2U);
  EXPECT_EQ(t.move_count(), 3U);
  EXPECT_TRUE(has_edge(t, m, {0, 0}, {1, 0}));
  EXPECT_FALSE(has_edge(t, m, {1, 0}, {0, 0}));
  EXPECT_TRUE(has_edge(t, m, {1, 0}, {2, 0}));
  EXPECT_TRUE(has_edge(t, m, {2, 0}, {1, 0}));
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(t.distances_from(id(m, 2, 0)), (std::vector<std::int32_t>{-1, 1, 0}));
  EXPECT_EQ(t.distances_from(id(m, 1, 0)), (std::vector<std::int32_t>{-1, 0, 1}));
  EXPECT_EQ(t.diameter(), 2);
}

TEST(Topology, DistancesToAndNeighboursFollowTheMoves) {
  // ">>." : (0)->(1), (1)->(2), (2)->(1).
  const GridMap m = afada_map({">>."});
  const Topology t(m);
  EXPECT_EQ(t.distances_to(id(m, 0, 0)), (std::vector<std::int32_t>{0, -1, -1}));
  EXPECT_EQ(t.distances_to(id(m, 2, 0)), (std::vector<std::int32_t>{2, 1, 0}));
  EXPECT_EQ(t.moves_out_of(id(m, 1, 0)), (std::vector<CellId>{id(m, 2, 0)}));
  EXPECT_EQ(t.moves_into(id(m, 1, 0)), (std::vector<CellId>{id(m, 0, 0), id(m, 2, 0)}));
  EXPECT_TRUE(t.moves_into(id(m, 0, 0)).empty());
}

TEST(Topology, AMoveFilterLeavesMovesOut) {
  // An open row of four without the moves between x = 1 and x = 2 (both ways).
  const GridMap m = afada_map({"...."});
  const Topology t(m, {}, [](Position a, Position b) { return std::min(a.x, b.x) != 1; });
  EXPECT_EQ(t.move_count(), 4U);
  EXPECT_EQ(t.link_count(), 3U);  // the cells still talk: only the moves are gone
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), (std::vector<std::int32_t>{0, 1, -1, -1}));
  EXPECT_EQ(t.distances_to(id(m, 3, 0)), (std::vector<std::int32_t>{-1, -1, 1, 0}));
}

TEST(Topology, EveryEdgeIsAnAllowedMove) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/features.map");
  const Topology t(m);
  std::size_t expected_moves = 0;
  for (int y = 0; y < m.height(); ++y) {
    for (int x = 0; x < m.width(); ++x) {
      for (Direction d : kDirections) {
        const Position q = step({x, y}, d);
        const bool allowed = m.can_move({x, y}, d);
        expected_moves += allowed ? 1U : 0U;
        if (m.inside(q)) {
          EXPECT_EQ(has_edge(t, m, {x, y}, q), allowed) << to_string({x, y}) << direction_letter(d);
        }
      }
    }
  }
  EXPECT_EQ(t.move_count(), expected_moves);
}

TEST(Topology, DemoParking) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 16U);
  EXPECT_EQ(t.link_count(), 24U);
  // 8 aisle-bay pairs both ways (16), the turn at the top (1), 3 up and 3 down.
  EXPECT_EQ(t.move_count(), 23U);
  // From the entry (1,3): up the left aisle, across the top, down the right one;
  // each bay one step off the aisle cell beside it.
  EXPECT_EQ(t.distances_from(id(m, 1, 3)), grid_of({{4, 3, 4, 5}, {3, 2, 5, 6}, {2, 1, 6, 7}, {1, 0, 7, 8}}));
  // From the exit (2,3) only its own bay is reachable.
  EXPECT_EQ(t.distances_from(id(m, 2, 3)),
            grid_of({{-1, -1, -1, -1}, {-1, -1, -1, -1}, {-1, -1, -1, -1}, {-1, -1, 0, 1}}));
  // From the bottom-left bay: the whole loop plus the last bay.
  EXPECT_EQ(t.diameter(), 9);
}

TEST(Topology, DistancesMatchReferenceBfsOnShippedMaps) {
  for (const char* file : {"room-32-32-4.map", "maze-32-32-2.map"}) {
    SCOPED_TRACE(file);
    const GridMap m = GridMap::read(std::string(AFADA_SOURCE_DIR) + "/networks/" + file);
    const Topology t(m);
    EXPECT_EQ(t.vertex_count(), m.cell_count());
    int checked = 0;
    for (std::uint32_t v = 0; v < m.slot_count() && checked < 6; v += 37) {
      const Position p = m.position_of(CellId{v});
      if (!m.has_cell(p)) continue;
      ++checked;
      EXPECT_EQ(t.distances_from(CellId{v}), reference_bfs(m, p)) << to_string(p);
    }
    EXPECT_EQ(checked, 6);
  }
}

TEST(Topology, DiameterMatchesReferenceBfsOnShippedMap) {
  const GridMap m = GridMap::read(std::string(AFADA_SOURCE_DIR) + "/networks/room-32-32-4.map");
  const Topology t(m);
  std::int32_t best = 0;
  for (std::uint32_t v = 0; v < m.slot_count(); ++v) {
    for (std::int32_t d : reference_bfs(m, m.position_of(CellId{v}))) best = std::max(best, d);
  }
  EXPECT_GT(best, 31);  // at least corner to corner along one side
  EXPECT_EQ(t.diameter(), best);
  EXPECT_EQ(t.stats().diameter, best);
  EXPECT_EQ(t.stats().cells, 682U);
  EXPECT_EQ(t.move_count(), 2 * t.link_count());  // movingai maps are two-way
}

// On one-way maps too (directed, not strongly connected: the largest finite
// distance), and on the parking demo with its bays.
TEST(Topology, DiameterMatchesReferenceBfsOnOneWayMaps) {
  for (const char* file : {AFADA_TEST_DATA_DIR "/features.map", AFADA_SOURCE_DIR "/parking/lot-50.map",
                           AFADA_SOURCE_DIR "/networks/dynamic-10x6.map"}) {
    const GridMap m = GridMap::read(file);
    std::int32_t best = 0;
    for (std::uint32_t v = 0; v < m.slot_count(); ++v) {
      for (std::int32_t d : reference_bfs(m, m.position_of(CellId{v}))) best = std::max(best, d);
    }
    EXPECT_EQ(Topology(m).diameter(), best) << file;
  }
}

// The diameter's BFS from every cell reports how far it is (for a progress line on
// large maps), and ends at every cell done.
TEST(Topology, DiameterReportsProgress) {
  const GridMap m = GridMap::open_grid(40, 30);
  const Topology t(m);
  std::size_t calls = 0, last = 0;
  bool rising = true;
  const int d = t.diameter([&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 1200U);
    rising = rising && done > last;
    last = done;
    ++calls;
  });
  EXPECT_EQ(d, 68);
  EXPECT_GT(calls, 0U);
  EXPECT_TRUE(rising);
  EXPECT_EQ(last, 1200U);
}

TEST(Topology, DistancesMatchReferenceBfsOnOneWayMap) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/features.map");
  const Topology t(m);
  for (std::uint32_t v = 0; v < m.slot_count(); ++v) {
    EXPECT_EQ(t.distances_from(CellId{v}), reference_bfs(m, m.position_of(CellId{v}))) << v;
  }
}

TEST(Topology, AbsentSourceGivesAllMinusOne) {
  const GridMap m = afada_map({".@.", "..."});
  const Topology t(m);
  EXPECT_EQ(t.distances_from(id(m, 1, 0)), std::vector<std::int32_t>(6, -1));
  std::vector<bool> present(6, true);
  present[m.id_of({0, 0}).value] = false;
  const Topology t2(GridMap::open_grid(3, 2), present);
  EXPECT_EQ(t2.distances_from(CellId{0}), std::vector<std::int32_t>(6, -1));
}

TEST(Topology, PresentMaskRemovesCells) {
  const GridMap m = GridMap::open_grid(3, 3);
  std::vector<bool> present(9, true);
  present[m.id_of({1, 1}).value] = false;
  const Topology t(m, present);
  EXPECT_EQ(t.vertex_count(), 8U);
  EXPECT_EQ(t.link_count(), 8U);
  EXPECT_EQ(t.move_count(), 16U);
  EXPECT_EQ(t.vertex_of(id(m, 1, 1)), -1);
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), grid_of({{0, 1, 2}, {1, -1, 3}, {2, 3, 4}}));
  EXPECT_EQ(t.diameter(), 4);

  // Removing the middle column cuts the grid in two.
  for (int y = 0; y < 3; ++y) present[m.id_of({1, y}).value] = false;
  const Topology cut(m, present);
  EXPECT_EQ(cut.vertex_count(), 6U);
  EXPECT_EQ(cut.link_count(), 4U);
  EXPECT_EQ(cut.move_count(), 8U);
  EXPECT_EQ(cut.distances_from(id(m, 0, 0)), grid_of({{0, -1, -1}, {1, -1, -1}, {2, -1, -1}}));
  EXPECT_EQ(cut.diameter(), 2);
}

TEST(Topology, PresentMaskKeepsOneWayRules) {
  // A present mask equal to the map's own cells gives the same graph.
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  const Topology a(m);
  const Topology b(m, std::vector<bool>(16, true));
  EXPECT_EQ(a.move_count(), b.move_count());
  EXPECT_EQ(a.link_count(), b.link_count());
  for (std::uint32_t v = 0; v < 16; ++v) EXPECT_EQ(a.distances_from(CellId{v}), b.distances_from(CellId{v})) << v;
}

TEST(Topology, AddedCellOnBlockedSlotIsOpenTwoWay) {
  // "<@>": neither one-way cell points at the middle slot, which the map blocks.
  const GridMap m = afada_map({"<@>"});
  const Topology without(m);
  EXPECT_EQ(without.vertex_count(), 2U);
  EXPECT_EQ(without.link_count(), 0U);
  EXPECT_EQ(without.move_count(), 0U);

  const Topology with(m, std::vector<bool>(3, true));
  EXPECT_EQ(with.vertex_count(), 3U);
  EXPECT_EQ(with.link_count(), 2U);
  EXPECT_EQ(with.move_count(), 2U);  // only the added cell's own moves, both ways out
  EXPECT_TRUE(has_edge(with, m, {1, 0}, {0, 0}));
  EXPECT_TRUE(has_edge(with, m, {1, 0}, {2, 0}));
  EXPECT_FALSE(has_edge(with, m, {0, 0}, {1, 0}));
  EXPECT_FALSE(has_edge(with, m, {2, 0}, {1, 0}));
  EXPECT_EQ(with.distances_from(id(m, 1, 0)), (std::vector<std::int32_t>{1, 0, 1}));
  EXPECT_EQ(with.distances_from(id(m, 0, 0)), (std::vector<std::int32_t>{0, -1, -1}));

  // An added cell between two ordinary cells joins them both ways.
  const GridMap n = afada_map({".@."});
  const Topology joined(n, std::vector<bool>(3, true));
  EXPECT_EQ(joined.move_count(), 4U);
  EXPECT_EQ(joined.distances_from(id(n, 0, 0)), (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(joined.distances_from(id(n, 2, 0)), (std::vector<std::int32_t>{2, 1, 0}));

  // Next to a bay it is an ordinary non-bay cell: it may enter the bay and the bay
  // may leave to it.
  const GridMap b = afada_map({"P@P"});
  const Topology bays(b, std::vector<bool>(3, true));
  EXPECT_EQ(bays.move_count(), 4U);
  EXPECT_EQ(bays.distances_from(id(b, 0, 0)), (std::vector<std::int32_t>{0, 1, 2}));
}

TEST(Topology, DiameterOfOpenGrids) {
  for (int w = 1; w <= 6; ++w) {
    for (int h = 1; h <= 6; ++h) {
      const Topology t(GridMap::open_grid(w, h));
      EXPECT_EQ(t.diameter(), (w - 1) + (h - 1)) << w << "x" << h;
      EXPECT_EQ(t.vertex_count(), static_cast<std::size_t>(w * h));
      EXPECT_EQ(t.link_count(), static_cast<std::size_t>((w - 1) * h + w * (h - 1))) << w << "x" << h;
      EXPECT_EQ(t.move_count(), 2 * t.link_count());
    }
  }
  EXPECT_EQ(Topology(GridMap::open_grid(12, 7)).diameter(), 17);
}

TEST(Topology, DirectedRing) {
  const GridMap m = afada_map({">>v", "^@v", "^<<"});
  const Topology t(m);
  EXPECT_EQ(t.vertex_count(), 8U);
  EXPECT_EQ(t.link_count(), 8U);
  EXPECT_EQ(t.move_count(), 8U);
  EXPECT_EQ(t.diameter(), 7);
  EXPECT_EQ(t.distances_from(id(m, 0, 0)), grid_of({{0, 1, 2}, {7, -1, 3}, {6, 5, 4}}));
  EXPECT_EQ(t.distances_from(id(m, 2, 2)), grid_of({{4, 5, 6}, {3, -1, 7}, {2, 1, 0}}));

  const GridMap big = afada_map({">>>>v", "^@@@v", "^@@@v", "^<<<<"});
  const Topology tb(big);
  EXPECT_EQ(tb.vertex_count(), 14U);
  EXPECT_EQ(tb.move_count(), 14U);
  EXPECT_EQ(tb.diameter(), 13);
  // Every ordered pair is reachable and the distances from each cell are 0..13.
  for (CellId c : {id(big, 0, 0), id(big, 4, 0), id(big, 4, 3), id(big, 0, 2)}) {
    auto d = tb.distances_from(c);
    std::vector<std::int32_t> finite;
    for (std::int32_t x : d) {
      if (x >= 0) finite.push_back(x);
    }
    std::sort(finite.begin(), finite.end());
    std::vector<std::int32_t> expect(14);
    for (std::size_t i = 0; i < 14; ++i) expect[i] = static_cast<std::int32_t>(i);
    EXPECT_EQ(finite, expect);
  }
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

TEST(TopologyPaths, ShortestPathFollowsMovesAndIsEmptyWithoutOne) {
  const GridMap map = GridMap::parse("type afada\nheight 3\nwidth 4\nmap\n....\n.@@.\n>>>.\n", "paths");
  const Topology topo(map);
  const auto path = topo.shortest_path(map.id_of({0, 2}), map.id_of({3, 0}));
  ASSERT_EQ(path.size(), 6U);  // 5 moves
  EXPECT_EQ(path.front(), map.id_of({0, 2}));
  EXPECT_EQ(path.back(), map.id_of({3, 0}));
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Position a = map.position_of(path[i - 1]);
    const Position b = map.position_of(path[i]);
    bool legal = false;
    for (Direction d : kDirections) legal |= step(a, d) == b && map.can_move(a, d);
    EXPECT_TRUE(legal) << to_string(a) << " -> " << to_string(b);
  }
  EXPECT_EQ(static_cast<int>(path.size()) - 1, topo.distances_from(map.id_of({0, 2}))[map.id_of({3, 0}).value]);
  EXPECT_EQ(topo.shortest_path(map.id_of({1, 0}), map.id_of({1, 0})).size(), 1U);
  // The bottom row is one-way east, so going back west takes the top row: 7 moves.
  EXPECT_EQ(topo.shortest_path(map.id_of({3, 2}), map.id_of({0, 2})).size(), 8U);
  EXPECT_TRUE(topo.shortest_path(map.id_of({0, 0}), map.id_of({1, 1})).empty());  // (1,1) is no cell
}

}  // namespace
}  // namespace afada
