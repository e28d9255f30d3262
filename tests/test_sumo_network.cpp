// SUMO networks from maps: a junction per cell at its centre, a one-lane edge per
// allowed move whose length is the cell size, one-way cells as one-way edges,
// bays as dead ends that can be left; built by netconvert without a warning,
// loaded by stock sumo without a warning, and the same bytes every time.
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <set>

#include "cli_fixture.hpp"
#include "core/topology.hpp"
#include "sumo_files/sumo_network.hpp"
#include "xml_lines.hpp"

namespace afada {
namespace {

using testing::slurp;

// The paper's 4x4 parking demo: bays left and right, a one-way aisle up and down.
const char* kParkingDemo = "type afada\nheight 4\nwidth 4\nmap\nP>vP\nP^vP\nP^vP\nP^vP\nentry 1 3\nexit 2 3\n";

struct Lane {
  std::string edge;
  double length;
};

std::vector<Lane> lanes_of(const std::string& net) {
  std::vector<Lane> out;
  for (const std::string& line : testing::elements(net, "lane")) {
    const std::string id = *testing::attribute(line, "id");
    out.push_back({id.substr(0, id.size() - 2), std::stod(*testing::attribute(line, "length"))});  // "<edge>_0"
  }
  return out;
}

class SumoNetwork : public testing::CliTest {};

TEST_F(SumoNetwork, OneEdgePerAllowedMoveEachACellLong) {
  const GridMap map = GridMap::parse(kParkingDemo, "parking-demo");
  sumo::NetworkOptions o;
  o.cell_size_m = 5.0;
  const sumo::NetworkFiles f = sumo::write_network(map, o, dir_, "demo");
  const std::vector<Lane> lanes = lanes_of(slurp(f.net));
  // Exactly the moves of the map's own move graph, and nothing else.
  std::set<std::string> expected;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      for (Direction d : kDirections) {
        const Position p{x, y}, q = step(p, d);
        if (map.has_cell(p) && map.has_cell(q) && map.can_move(p, d)) expected.insert(sumo::edge_id(p, q));
      }
    }
  }
  std::set<std::string> got;
  for (const Lane& l : lanes) {
    got.insert(l.edge);
    EXPECT_NEAR(l.length, 5.0, 0.005) << l.edge;
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got.size(), static_cast<std::size_t>(Topology(map).stats().moves));
  // One-way aisle: up the left column, down the right one; never against it.
  EXPECT_TRUE(got.count("c1_3-c1_2"));
  EXPECT_FALSE(got.count("c1_2-c1_3"));
  EXPECT_TRUE(got.count("c2_0-c2_1"));
  EXPECT_FALSE(got.count("c2_1-c2_0"));
  // A bay is a dead end that can be left again: an edge in and an edge out.
  EXPECT_TRUE(got.count("c1_1-c0_1"));
  EXPECT_TRUE(got.count("c0_1-c1_1"));
  EXPECT_FALSE(got.count("c0_1-c0_2"));  // bays never lead into bays
}

// The oracle reads which cells a vehicle is between from SUMO's edge id alone:
// every id edge_id writes reads back to its cells, and nothing else reads at all.
TEST(SumoEdgeId, ReadsBackWhatEdgeIdWritesAndNothingElse) {
  for (const auto& [from, to] : std::vector<std::pair<Position, Position>>{
           {{0, 0}, {1, 0}},
           {{1, 0}, {0, 0}},
           {{9, 10}, {10, 10}},
           {{41, 39}, {41, 38}},
           {{123, 4567}, {123, 4568}},
           {{std::numeric_limits<int>::max(), 0}, {std::numeric_limits<int>::max() - 1, 0}}}) {
    const std::string id = sumo::edge_id(from, to);
    const auto back = sumo::parse_edge_id(id);
    ASSERT_TRUE(back) << id;
    EXPECT_EQ(back->first, from) << id;
    EXPECT_EQ(back->second, to) << id;
  }
  for (const char* other :
       {"", "c1_2", "c1_2-", "c1_2-c1_3x", "c1_2-c1_3-c1_4", ":c1_2_0", "c1_2_0", "c01_2-c1_3", "c1_2-c1_03",
        "c-1_2-c0_2", "c+1_2-c2_2", "c1_2c1_3", "d1_2-c1_3", "c1_2-c1_", "c1__2-c1_3", "c99999999999_2-c1_2"}) {
    EXPECT_FALSE(sumo::parse_edge_id(other)) << other;
  }
  EXPECT_TRUE(sumo::parse_edge_id("c0_0-c0_1"));  // a lone zero is a number
}

// A vehicle may arrive from any side and leave to any side (U-turns included):
// every edge into a junction connects to every edge out of it.
TEST_F(SumoNetwork, EveryArrivalConnectsToEveryDeparture) {
  const GridMap map = GridMap::read(AFADA_SOURCE_DIR "/networks/passing-bay.map");
  const std::string net = slurp(sumo::write_network(map, {}, dir_, "bay").net);
  std::set<std::pair<std::string, std::string>> connections;
  for (const std::string& line : testing::elements(net, "connection")) {
    connections.insert({*testing::attribute(line, "from"), *testing::attribute(line, "to")});
  }
  std::size_t pairs = 0;
  for (const Lane& in : lanes_of(net)) {
    for (const Lane& out : lanes_of(net)) {
      const std::string junction = in.edge.substr(in.edge.find('-') + 1);
      if (out.edge.rfind(junction + "-", 0) != 0) continue;
      ++pairs;
      EXPECT_TRUE(connections.count({in.edge, out.edge})) << in.edge << " -> " << out.edge;
    }
  }
  EXPECT_GT(pairs, 20U);
}

TEST_F(SumoNetwork, JunctionsSitAtCellCentresNorthUp) {
  const GridMap map = GridMap::parse(kParkingDemo, "parking-demo");
  const std::string nodes = sumo::nodes_xml(map, {});
  EXPECT_NE(nodes.find(R"(<node id="c0_0" x="0.000" y="24.000" type="unregulated"/>)"), std::string::npos) << nodes;
  EXPECT_NE(nodes.find(R"(<node id="c3_3" x="24.000" y="0.000" type="unregulated"/>)"), std::string::npos);
  const sumo::NetworkFiles f = sumo::write_network(map, {}, dir_, "demo");
  const std::string net = slurp(f.net);
  EXPECT_NE(net.find(R"(<junction id="c1_1" type="unregulated" x="8.00" y="16.00")"), std::string::npos);
}

TEST_F(SumoNetwork, SameMapSameBytesAndStockSumoLoadsItQuietly) {
  const GridMap map = GridMap::read(AFADA_SOURCE_DIR "/networks/room-32-32-4.map");
  const auto a = sumo::write_network(map, {}, dir_ / "a", "room-32-32-4");
  const auto b = sumo::write_network(map, {}, dir_ / "b", "room-32-32-4");
  EXPECT_TRUE(slurp(a.net) == slurp(b.net)) << "two builds differ";
  EXPECT_EQ(slurp(a.net).find("generated on"), std::string::npos) << "no build time in the file";
  // The shipped network is this one.
  EXPECT_TRUE(slurp(a.net) == slurp(AFADA_SOURCE_DIR "/networks/sumo/room-32-32-4.net.xml"))
      << "networks/sumo is stale: run scripts/make_networks.sh";
  const auto [status, output] =
      testing::shell("SUMO_HOME=/usr/share/sumo sumo -n " + a.net.string() + " --end 1 --no-step-log");
  EXPECT_EQ(status, 0);
  EXPECT_EQ(output, "") << "sumo said something loading the network";
}

TEST_F(SumoNetwork, FailedBuildLeavesNothingBehind) {
  const GridMap map = GridMap::parse(kParkingDemo, "parking-demo");
  sumo::NetworkOptions o;
  o.cell_size_m = 0.0;
  EXPECT_THROW(sumo::write_network(map, o, dir_, "demo"), std::invalid_argument);
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
}

TEST_F(SumoNetwork, CommandLine) {
  const std::string map = write("demo.map", kParkingDemo);
  const auto r = afada("net " + map + " --out " + (dir_ / "out").string() + " --cell-size 6");
  ASSERT_EQ(r.exit_code, 0) << r.output();
  for (const char* ext : {".nod.xml", ".edg.xml", ".net.xml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / (std::string("demo") + ext))) << ext;
  }
  for (const Lane& l : lanes_of(slurp(dir_ / "out" / "demo.net.xml"))) EXPECT_NEAR(l.length, 6.0, 0.005);
  EXPECT_EQ(afada("net --help").exit_code, 0);
  const auto bad = afada("net " + write("bad.map", "type afada\nheight 1\nwidth 2\nmap\n.x\n") + " --out " +
                         (dir_ / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.map:5:"), std::string::npos) << bad.err;
  EXPECT_EQ(afada("net " + map + " --out " + (dir_ / "o2").string() + " --cell-size 0").exit_code, 2);
}

// A map without a single move between two cells makes no SUMO network (netconvert
// fails on a network without edges): refused before anything is written, in words.
TEST_F(SumoNetwork, AMapWithoutAMoveIsRefusedBeforeAnythingIsWritten) {
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"one.map", "type octile\nheight 1\nwidth 1\nmap\n.\n"},
                                                        {"apart.map", "type octile\nheight 1\nwidth 3\nmap\n.@.\n"},
                                                        {"bays.map", "type afada\nheight 1\nwidth 2\nmap\nPP\n"}}) {
    const auto out = dir_ / ("out-" + name);
    const auto r = afada("net " + write(name, text) + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output();
    EXPECT_NE(r.err.find(name + ": no move between two cells"), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(r.err.find("netconvert"), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << name;
  }
}

}  // namespace
}  // namespace afada
