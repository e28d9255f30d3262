// movingai .scen files: the shipped benchmark scenarios read unchanged, instances of
// n agents checked against their map, and every malformed input named by line.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/input_error.hpp"
#include "core/movingai_scen.hpp"

namespace afada {
namespace {

const std::filesystem::path kNetworks = std::filesystem::path(AFADA_SOURCE_DIR) / "networks";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MovingAiScen, ShippedScenariosReadUnchanged) {
  const MovingAiScen scen = MovingAiScen::read(kNetworks / "random-32-32-10-random-1.scen");
  ASSERT_EQ(scen.tasks.size(), 461U);  // 462 lines: the header and 461 tasks
  const ScenTask& t = scen.tasks[0];
  EXPECT_EQ(t.bucket, 3);
  EXPECT_EQ(t.map_file, "random-32-32-10.map");
  EXPECT_EQ(t.start, (Position{11, 6}));
  EXPECT_EQ(t.goal, (Position{7, 18}));
  EXPECT_DOUBLE_EQ(t.optimal_length, 13.65685425);
  EXPECT_EQ(t.line, 2);

  const GridMap map = GridMap::read(kNetworks / "random-32-32-10.map");
  for (std::size_t n : {20U, 50U, 100U}) EXPECT_EQ(scen.first(n, map).size(), n);
  const GridMap room = GridMap::read(kNetworks / "room-32-32-4.map");
  EXPECT_EQ(MovingAiScen::read(kNetworks / "room-32-32-4-random-1.scen").first(100, room).size(), 100U);
}

TEST(MovingAiScen, MalformedFilesNameTheLine) {
  const std::string head = "version 1\n";
  const std::string ok = "0\tm.map\t4\t1\t0\t0\t3\t0\t3\n";
  EXPECT_NE(error_of([] { MovingAiScen::parse("", "s.scen"); }).find("s.scen:1: unexpected end of file"),
            std::string::npos);
  EXPECT_NE(error_of([] { MovingAiScen::parse("versin 1\n", "s.scen"); }).find("s.scen:1: expected 'version 1'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              MovingAiScen::parse(head + ok + "0\tm.map\t4\t1\t0\t0\t3\n", "s.scen");
            }).find("s.scen:3: expected 9 fields"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              MovingAiScen::parse(head + "0\tm.map\t4\t1\tx\t0\t3\t0\t3\n", "s.scen");
            }).find("s.scen:2: expected whole numbers"),
            std::string::npos);
  EXPECT_NE(error_of([] { MovingAiScen::read("/nonexistent.scen"); }).find("cannot open"), std::string::npos);
}

TEST(MovingAiScen, InstancesAreCheckedAgainstTheMap) {
  const GridMap map = GridMap::parse("type octile\nheight 1\nwidth 4\nmap\n..@.\n", "m.map");
  auto scen = [](const std::string& rows) { return MovingAiScen::parse("version 1\n" + rows, "s.scen"); };
  EXPECT_EQ(scen("0\tm.map\t4\t1\t0\t0\t3\t0\t3\n").first(1, map).size(), 1U);
  EXPECT_NE(error_of([&] {
              scen("0\tm.map\t5\t1\t0\t0\t3\t0\t3\n").first(1, map);
            }).find("s.scen:2: the task is for a 5x1 map"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { scen("0\tm.map\t4\t1\t2\t0\t3\t0\t3\n").first(1, map); }).find("the start (2,0) is not a cell"),
      std::string::npos);
  EXPECT_NE(
      error_of([&] { scen("0\tm.map\t4\t1\t0\t0\t9\t0\t3\n").first(1, map); }).find("the goal (9,0) is not a cell"),
      std::string::npos);
  EXPECT_NE(error_of([&] {
              scen("0\tm.map\t4\t1\t0\t0\t3\t0\t3\n0\tm.map\t4\t1\t1\t0\t3\t0\t2\n").first(2, map);
            }).find("s.scen:3: the goal (3,0) is shared"),
            std::string::npos);
  EXPECT_NE(error_of([&] { scen("0\tm.map\t4\t1\t0\t0\t3\t0\t3\n").first(2, map); }).find("2 agents asked for"),
            std::string::npos);
}

}  // namespace
}  // namespace afada
