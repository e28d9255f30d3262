// What sumo-gui is asked to show, without sumo-gui (tests/fake_sumo_api.hpp): a
// square per cell, recoloured only when its colour changes, and a frame every so
// many seconds from the scenario's start.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "fake_sumo_api.hpp"
#include "sumo/sumo_gui_view.hpp"

namespace afada {
namespace {

class SumoGuiViewTest : public ::testing::Test {
 protected:
  GridMap map_ = GridMap::parse("type octile\nheight 1\nwidth 3\nmap\n.@.\n", "line.map");
  sumo::NetworkCells cells_{map_};
  testing::FakeSumoApi sumo_;
  std::vector<std::string> errors_;
  sumo::SumoGuiView view_{cells_, 8.0, sumo_, [this](const std::string& e) { errors_.push_back(e); }};
};

TEST_F(SumoGuiViewTest, EveryCellIsPaintedAndRecolouredWhenItChanges) {
  sumo::Rgba colour{1, 2, 3, 255};
  view_.paint_cells([&colour](Position) { return colour; });
  ASSERT_EQ(sumo_.polygons.size(), 2U);  // the two cells, not the wall
  EXPECT_EQ(sumo_.polygons.count("cell_0_0"), 1U);
  EXPECT_EQ(sumo_.polygons.count("cell_2_0"), 1U);
  colour = {9, 9, 9, 255};
  view_.after_step(0.1);
  EXPECT_EQ(sumo_.polygons.at("cell_0_0"), colour);
  EXPECT_EQ(sumo_.polygons.at("cell_2_0"), colour);
  EXPECT_TRUE(errors_.empty());
}

TEST_F(SumoGuiViewTest, FramesFromTheScenariosStartEverySoManySeconds) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-gui-view-frames";
  view_.take_frames({1.0, dir, 80, 60});
  for (int k = 1; k <= 5; ++k) view_.after_step(0.5 * k);  // the warm-up: no frames yet
  EXPECT_TRUE(sumo_.screenshots.empty());
  view_.begin_scenario(2.5);
  for (int k = 6; k <= 12; ++k) view_.after_step(0.5 * k);  // 3.0 .. 6.0 s
  // Due at 2.5, 3.5, 4.5 and 5.5 s, each taken at the first step from then on.
  ASSERT_EQ(sumo_.screenshots.size(), 4U);
  EXPECT_EQ(sumo_.screenshots[0], (dir / "frame_00000.png").string());
  EXPECT_EQ(sumo_.screenshots[3], (dir / "frame_00003.png").string());
  EXPECT_EQ(view_.frames_taken(), 4U);
  std::filesystem::remove_all(dir);
}

// A view that cannot take screenshots says so once, not at every frame.
TEST_F(SumoGuiViewTest, ARefusedScreenshotIsOneError) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-gui-view-refused";
  view_.begin_scenario(0.0);
  view_.take_frames({0.5, dir, 80, 60});
  sumo_.refuse_screenshots = true;
  for (int k = 1; k <= 10; ++k) view_.after_step(0.5 * k);
  EXPECT_EQ(errors_.size(), 1U);
  EXPECT_EQ(view_.frames_taken(), 0U);
  EXPECT_THROW(view_.take_frames({0.0, dir, 80, 60}), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace afada
