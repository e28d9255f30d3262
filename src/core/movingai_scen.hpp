// movingai MAPF scenario files (`.scen`), read unchanged: "version 1", then one task
// per line, tab-separated: bucket, map file, map width, map height, start x, start
// y, goal x, goal y, optimal length. Agent i of an instance with n agents takes
// task i (the benchmark's convention: the first n tasks).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/grid_map.hpp"

namespace afada {

struct ScenTask {
  int bucket = 0;
  std::string map_file;
  int map_width = 0;
  int map_height = 0;
  Position start;
  Position goal;
  double optimal_length = 0.0;
  int line = 0;  // where it was read, for messages
};

struct MovingAiScen {
  std::string source;
  std::vector<ScenTask> tasks;

  // Throws InputError naming the file, the line and what was expected.
  static MovingAiScen read(const std::filesystem::path& file);
  static MovingAiScen parse(const std::string& text, const std::string& source_name);

  // The first `agents` tasks, checked against `map`: sizes agree, starts and goals
  // are cells, no two agents share a start or a goal. Throws InputError.
  std::vector<ScenTask> first(std::size_t agents, const GridMap& map) const;
};

}  // namespace afada
