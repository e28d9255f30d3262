// The replay recorder's files, from hand-made traces: stock SUMO's route file with
// a stop at every cell, released when the run released it, and its configuration.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "cli_fixture.hpp"
#include "sumo/replay_recorder.hpp"

namespace afada {
namespace {

TEST(ReplayRecorder, EachVehicleByDepartureWithAStopAtEveryCellItRestedOn) {
  sumo::SumoWorldParams p;  // 8 m cells, 0.1 s steps
  sumo::ReplayRecorder replay(p);
  replay.entered(VehicleId{2}, 1.5, "c0_0-c1_0", false);
  replay.entered(VehicleId{0}, 0.0, "c3_0-c2_0", false);
  replay.released(VehicleId{0}, 2.0, {"c2_0-c2_1"}, true);  // into a bay: a parking stop
  replay.released(VehicleId{0}, 9.0, {"c2_1-c2_0"}, false);
  replay.left(VehicleId{0}, 12.0);
  // Driving through c2_0 and c3_0 without stopping: one stop, at the end of the drive.
  replay.released(VehicleId{2}, 3.0, {"c1_0-c2_0", "c2_0-c3_0", "c3_0-c4_0"}, false);
  EXPECT_EQ(replay.routes_xml(),
            "<!-- afada replay: each vehicle's cells as stops, released when the run released them -->\n"
            "<routes>\n"
            "    <vType id=\"afada\" length=\"3.20\" minGap=\"0\" maxSpeed=\"8.00\" accel=\"2.60\" decel=\"4.50\" "
            "sigma=\"0\" speedDev=\"0\"/>\n"
            "    <vehicle id=\"v0\" type=\"afada\" depart=\"0.00\" departLane=\"0\" departPos=\"8.00\" "
            "departSpeed=\"0\">\n"
            "        <route edges=\"c3_0-c2_0 c2_0-c2_1 c2_1-c2_0\"/>\n"
            "        <stop lane=\"c3_0-c2_0_0\" endPos=\"8.00\" until=\"1.90\"/>\n"
            "        <stop lane=\"c2_0-c2_1_0\" endPos=\"8.00\" parking=\"true\" until=\"9.00\"/>\n"
            "        <stop lane=\"c2_1-c2_0_0\" endPos=\"8.00\" until=\"12.00\"/>\n"
            "    </vehicle>\n"
            "    <vehicle id=\"v2\" type=\"afada\" depart=\"1.50\" departLane=\"0\" departPos=\"8.00\" "
            "departSpeed=\"0\">\n"
            "        <route edges=\"c0_0-c1_0 c1_0-c2_0 c2_0-c3_0 c3_0-c4_0\"/>\n"
            "        <stop lane=\"c0_0-c1_0_0\" endPos=\"8.00\" until=\"2.90\"/>\n"
            "        <stop lane=\"c3_0-c4_0_0\" endPos=\"8.00\" duration=\"1e9\"/>\n"
            "    </vehicle>\n"
            "</routes>\n");
}

TEST(ReplayRecorder, TheConfigurationNamesTheNetworkAndEndsWhenTheRunDid) {
  sumo::SumoWorldParams p;
  p.step_s = 0.25;
  sumo::ReplayRecorder replay(p);
  replay.ended_at(42.5);
  const std::string config = replay.config_xml("network.net.xml");
  EXPECT_NE(config.find("<net-file value=\"network.net.xml\"/>"), std::string::npos) << config;
  EXPECT_NE(config.find("<step-length value=\"0.25\"/>"), std::string::npos) << config;
  EXPECT_NE(config.find("<end value=\"42.50\"/>"), std::string::npos) << config;
  EXPECT_NE(config.find("<time-to-teleport value=\"-1\"/>"), std::string::npos) << config;
  // The run's SUMO seed, as the run had it.
  EXPECT_NE(config.find(fmt::format("<seed value=\"{}\"/>", sumo::sumo_seed(p.seed))), std::string::npos) << config;
}

TEST(ReplayRecorder, WritesItsThreeFilesOrSaysWhichItCannot) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-replay-recorder";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  sumo::ReplayRecorder replay{sumo::SumoWorldParams{}};
  replay.entered(VehicleId{0}, 0.0, "c0_0-c1_0", false);
  replay.write(dir, "network.net.xml");
  EXPECT_EQ(testing::slurp(dir / "replay.rou.xml"), replay.routes_xml());
  EXPECT_EQ(testing::slurp(dir / "replay.sumocfg"), replay.config_xml("network.net.xml"));
  EXPECT_EQ(testing::slurp(dir / "replay.gui.xml"), sumo::ReplayRecorder::gui_xml());
  EXPECT_THROW(replay.write(dir / "missing", "network.net.xml"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace afada
