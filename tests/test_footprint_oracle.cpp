// Our footprint oracle on hand-made footprints: a fake SUMO (tests/fake_sumo_api.hpp)
// says where each body is, and the oracle says which cells they cover and which
// pairs share one, once per episode.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "fake_sumo_api.hpp"
#include "sumo/footprint_oracle.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada {
namespace {

using sumo::StepNews;

// A line of four 8 m cells; bodies of 3.2 m, so a cell's border is 4 m along an edge.
class FootprintOracleTest : public ::testing::Test {
 protected:
  GridMap map_ = GridMap::open_grid(4, 1);
  sumo::NetworkCells cells_{map_};
  sumo::SumoWorldParams params_;
  testing::FakeSumoApi sumo_;
  sumo::FootprintOracle oracle_{cells_, params_, sumo_};

  // Body `id` on the edge from cell x0 to cell x1, its front `front_m` along it.
  void place(const std::string& id, int x0, int x1, double front_m) {
    sumo_.places[id] = {sumo::edge_id({x0, 0}, {x1, 0}), front_m, std::nullopt};
  }
};

TEST_F(FootprintOracleTest, TwoBodiesInOneCellAreOneOverlapPerEpisode) {
  oracle_.add_ours(VehicleId{1});  // v0 and v1
  place("v0", 1, 2, 8.0);          // at rest in cell 2: its body is [4.8, 8] m, past the border
  place("v1", 1, 0, 8.0);          // at rest in cell 0
  oracle_.check(0.1, StepNews{{"v0", "v1"}, {}, {}, {}});
  EXPECT_TRUE(oracle_.overlaps().empty());
  EXPECT_EQ(oracle_.bodies_in_sumo(), 2U);
  // v1 drives east (it ended a stop: read again); each read is less than an edge on.
  const std::vector<std::pair<std::pair<int, int>, double>> drive = {
      {{0, 1}, 5.0}, {{0, 1}, 7.9}, {{1, 2}, 0.5}, {{1, 2}, 5.0}, {{1, 2}, 6.0}};
  double t = 0.1;
  for (std::size_t k = 0; k < drive.size(); ++k) {
    t += 0.1;
    place("v1", drive[k].first.first, drive[k].first.second, drive[k].second);
    oracle_.check(t, StepNews{{}, {}, {"v1"}, {}});
    // Its front past cell 2's border, it covers cell 1 behind it and cell 2 with v0.
    EXPECT_EQ(oracle_.overlaps().size(), k >= 3 ? 1U : 0U) << "read " << k;
  }
  ASSERT_EQ(oracle_.overlaps().size(), 1U);
  const sumo::SumoSafetyEvent& e = oracle_.overlaps()[0];
  EXPECT_NEAR(e.t_s, 0.5, 1e-9);
  EXPECT_EQ(e.cell, (Position{2, 0}));
  EXPECT_EQ(e.first, "v0");
  EXPECT_EQ(e.second, "v1");
  // v0 leaves SUMO: the episode ends; back in the same cell, it is a new one.
  oracle_.forget("v0");
  oracle_.check(t + 0.1, StepNews{});
  EXPECT_EQ(oracle_.bodies_in_sumo(), 1U);
  oracle_.check(t + 0.2, StepNews{{"v0"}, {}, {}, {}});
  ASSERT_EQ(oracle_.overlaps().size(), 2U);
  EXPECT_NEAR(oracle_.overlaps()[1].t_s, t + 0.2, 1e-9);
}

// Bodies at rest lie in their cells; one across a border covers both.
TEST_F(FootprintOracleTest, ABodyAcrossABorderCoversBothCells) {
  oracle_.add_ours(VehicleId{2});
  place("v0", 0, 1, 8.0);  // cell 1
  place("v1", 1, 2, 8.0);  // cell 2
  place("v2", 2, 3, 4.5);  // front 0.5 m into cell 3, tail [1.3, 4.5]: cells 2 and 3
  oracle_.check(0.1, StepNews{{"v0", "v1", "v2"}, {}, {}, {}});
  ASSERT_EQ(oracle_.overlaps().size(), 1U);
  EXPECT_EQ(oracle_.overlaps()[0].cell, (Position{2, 0}));
  EXPECT_EQ(oracle_.overlaps()[0].first, "v1");
  EXPECT_EQ(oracle_.overlaps()[0].second, "v2");
}

// A body parked off the lane has no lane position: it stands where its stop ends.
TEST_F(FootprintOracleTest, AParkedBodyStandsWhereItsStopEnds) {
  oracle_.add_ours(VehicleId{1});
  sumo_.places["v0"] = {sumo::edge_id({2, 0}, {3, 0}), std::nullopt, 8.0};
  place("v1", 2, 3, 7.0);
  oracle_.check(0.1, StepNews{{"v0", "v1"}, {}, {}, {}});
  ASSERT_EQ(oracle_.overlaps().size(), 1U);
  EXPECT_EQ(oracle_.overlaps()[0].cell, (Position{3, 0}));
}

// Ids that are not ours (any SUMO might report) are read in a table of their own,
// and a number past the vehicles given to SUMO is not ours either.
TEST_F(FootprintOracleTest, ForeignIdsAreWatchedToo) {
  oracle_.add_ours(VehicleId{0});
  place("v0", 0, 1, 8.0);
  place("car", 0, 1, 6.0);
  place("v07", 1, 2, 8.0);
  place("v5", 1, 2, 7.5);
  oracle_.check(0.1, StepNews{{"v0", "car", "v07", "v5"}, {}, {}, {}});
  ASSERT_EQ(oracle_.overlaps().size(), 2U);
  EXPECT_EQ(oracle_.overlaps()[0].first, "car");
  EXPECT_EQ(oracle_.overlaps()[0].second, "v0");
  EXPECT_EQ(oracle_.overlaps()[1].first, "v07");
  EXPECT_EQ(oracle_.overlaps()[1].second, "v5");
  EXPECT_EQ(oracle_.bodies_in_sumo(), 4U);
}

// A body that began a stop is read once more, then not again until it moves.
TEST_F(FootprintOracleTest, AStoppedBodyIsNotReadAgain) {
  oracle_.add_ours(VehicleId{0});
  place("v0", 0, 1, 8.0);
  oracle_.check(0.1, StepNews{{}, {"v0"}, {}, {}});  // SUMO holds it at its stop from the start
  EXPECT_EQ(oracle_.bodies_in_sumo(), 0U) << "a stop begun for a body it never read is no body";
  oracle_.moving_from("v0", 0.1);
  oracle_.check(0.2, StepNews{});
  oracle_.check(0.3, StepNews{{}, {"v0"}, {}, {}});
  const std::size_t reads = sumo_.asked_road.size();
  for (int k = 4; k < 20; ++k) oracle_.check(0.1 * k, StepNews{});
  EXPECT_EQ(sumo_.asked_road.size(), reads);
  EXPECT_EQ(oracle_.bodies_in_sumo(), 1U);
}

TEST_F(FootprintOracleTest, CountsSumosOwnCollisionsByPair) {
  sumo_.colliding_now = {"v0", "v1", "v2", "v3"};
  oracle_.check(0.1, StepNews{});
  EXPECT_EQ(oracle_.sumo_collisions(), 2U);
}

}  // namespace
}  // namespace afada
