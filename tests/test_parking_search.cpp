// Parking search by the cells (issue 6, §3): vehicles that know no map find vacant
// bays, greedily as the paper's demo does or down the cells' distance to the
// nearest vacant bay; the distance field is checked against an independent BFS.
#include <gtest/gtest.h>

#include <deque>
#include <set>

#include "core/input_error.hpp"
#include "experiments/scenario.hpp"
#include "experiments/traffic_run.hpp"

namespace afada {
namespace {

std::string demo(const std::string& search, int vehicles) {
  std::string y = "map: demo-4x4.map\nseed: 3\nduration_s: 900\nvehicles:\n";
  for (int i = 0; i < vehicles; ++i) {
    y += "  - {start: [1, 3], enter_s: " + std::to_string(6 * i + 1) + ", park: " + search +
         ", dwell_s: " + std::to_string(60 + 10 * i) + ", destinations: [[2, 3]], order: one, leave: true}\n";
  }
  return y;
}

class ParkingSearch : public testing::TestWithParam<const char*> {};

TEST_P(ParkingSearch, EveryVehicleParksInADistinctBayOrLeavesUnservedWhenTheLotIsFull) {
  const Scenario s = parse_scenario(demo(GetParam(), 10), "park.yaml", AFADA_SOURCE_DIR "/parking");
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  // Bays from the physical truth: where each parked vehicle stood still.
  std::set<Position> bays;
  std::size_t parked = 0;
  for (const VehicleOutcome& o : run.outcomes()) {
    if (!o.bay) continue;
    ++parked;
    EXPECT_EQ(s.map.at(*o.bay).kind, CellKind::Bay) << o.name;
    ASSERT_TRUE(o.parked_s && o.unparked_s);
    EXPECT_GE(*o.unparked_s - *o.parked_s, 60.0 - 1e-9) << o.name;  // it dwelt
    bays.insert(*o.bay);
  }
  // Eight bays and ten vehicles: the first eight park (the stays overlap), the others
  // find the lot full and leave unserved.
  EXPECT_EQ(parked, 8U);
  EXPECT_EQ(bays.size(), 8U);
}

INSTANTIATE_TEST_SUITE_P(Searches, ParkingSearch, testing::Values("greedy", "gradient"));

// The cells' distance to the nearest vacant bay equals a BFS over the moves the
// map allows, through non-bay cells, from the bays nobody stands on or is promised.
TEST(ParkingSearch, BayDistanceIsTheBfsDistanceToTheNearestVacantBay) {
  Scenario s = parse_scenario(demo("gradient", 3), "park.yaml", AFADA_SOURCE_DIR "/parking");
  for (VehicleSpec& v : s.vehicles) v.dwell_s = 5000;  // they stay parked
  s.duration_s = 120;
  TrafficRun run(s);
  run.run();
  const GridMap& map = s.map;
  const CellNetwork& net = run.network();
  std::set<Position> taken;
  for (const VehicleOutcome& o : run.outcomes()) {
    ASSERT_TRUE(o.bay) << o.name;
    taken.insert(*o.bay);
  }
  // Backwards BFS from the vacant bays over reversed moves, relaying only at non-bays.
  const std::uint16_t none = net.cell(map.id_of({1, 3}))->routing().max_diameter();
  std::vector<int> dist(map.slot_count(), -1);
  std::deque<Position> frontier;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (map.has_cell(p) && map.at(p).kind == CellKind::Bay && taken.count(p) == 0) {
        dist[map.id_of(p).value] = 0;
        frontier.push_back(p);
      }
    }
  }
  while (!frontier.empty()) {
    const Position q = frontier.front();
    frontier.pop_front();
    if (dist[map.id_of(q).value] > 0 && map.at(q).kind == CellKind::Bay) continue;
    for (Direction d : kDirections) {
      const Position p = step(q, d);  // p -> q is the move in direction opposite(d)
      if (!map.inside(p) || !map.has_cell(p) || map.at(p).kind == CellKind::Bay) continue;
      if (!GridMap::move_allowed(map.at(p), map.at(q), opposite(d))) continue;
      if (dist[map.id_of(p).value] >= 0) continue;
      dist[map.id_of(p).value] = dist[map.id_of(q).value] + 1;
      frontier.push_back(p);
    }
  }
  std::size_t checked = 0;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!map.has_cell(p)) continue;
      const int expected = dist[map.id_of(p).value];
      const std::uint16_t got = net.cell(map.id_of(p))->bay_distance();
      if (expected < 0) {
        EXPECT_GE(got, none) << to_string(p);
      } else {
        EXPECT_EQ(got, expected) << to_string(p);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16U);
  EXPECT_EQ(taken.size(), 3U);
}

TEST(ParkingSearch, SelfNavCannotPark) {
  const std::string y = "controller: self_nav\n" + demo("greedy", 1);
  EXPECT_THROW(parse_scenario(y, "park.yaml", AFADA_SOURCE_DIR "/parking"), InputError);
}

}  // namespace
}  // namespace afada
