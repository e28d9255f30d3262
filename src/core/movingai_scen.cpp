#include "core/movingai_scen.hpp"

#include <fmt/format.h>

#include <fstream>
#include <set>
#include <sstream>

#include "core/input_error.hpp"

namespace afada {

namespace {

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string f;
  while (in >> f) out.push_back(f);
  return out;
}

template <typename T>
bool parse_number(const std::string& s, T& out) {
  std::istringstream in(s);
  in >> out;
  return !in.fail() && in.eof();
}

}  // namespace

MovingAiScen MovingAiScen::read(const std::filesystem::path& file) {
  return parse(read_input_file(file, "scenario"), file.string());
}

MovingAiScen MovingAiScen::parse(const std::string& text, const std::string& source_name) {
  MovingAiScen scen;
  scen.source = source_name;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto f = fields(line);
    if (f.empty()) continue;
    if (!header) {
      double version = 0.0;
      if (f.size() != 2 || f[0] != "version" || !parse_number(f[1], version)) {
        throw InputError(source_name, n, fmt::format("expected 'version 1', found '{}'", line));
      }
      header = true;
      continue;
    }
    if (f.size() != 9) {
      throw InputError(source_name, n,
                       fmt::format("expected 9 fields (bucket, map, width, height, start x, start y, goal x, goal y, "
                                   "optimal length), found {}",
                                   f.size()));
    }
    ScenTask t;
    t.map_file = f[1];
    t.line = n;
    const bool ok = parse_number(f[0], t.bucket) && parse_number(f[2], t.map_width) &&
                    parse_number(f[3], t.map_height) && parse_number(f[4], t.start.x) &&
                    parse_number(f[5], t.start.y) && parse_number(f[6], t.goal.x) && parse_number(f[7], t.goal.y) &&
                    parse_number(f[8], t.optimal_length);
    if (!ok)
      throw InputError(source_name, n,
                       "expected whole numbers for bucket, size and cells, and a number for the length");
    scen.tasks.push_back(std::move(t));
  }
  if (!header) throw InputError(source_name, n + 1, "unexpected end of file, expected 'version 1'");
  return scen;
}

std::vector<ScenTask> MovingAiScen::first(std::size_t agents, const GridMap& map) const {
  if (agents > tasks.size()) {
    throw InputError(source, 0,
                     fmt::format("{} agents asked for, but the scenario has only {} tasks", agents, tasks.size()));
  }
  std::vector<ScenTask> out(tasks.begin(), tasks.begin() + static_cast<std::ptrdiff_t>(agents));
  std::set<Position> starts;
  std::set<Position> goals;
  for (const ScenTask& t : out) {
    if (t.map_width != map.width() || t.map_height != map.height()) {
      throw InputError(source, t.line,
                       fmt::format("the task is for a {}x{} map, but {} is {}x{}", t.map_width, t.map_height,
                                   map.name(), map.width(), map.height()));
    }
    for (const auto& [what, p] : {std::pair{"start", t.start}, std::pair{"goal", t.goal}}) {
      if (!map.has_cell(p)) {
        throw InputError(source, t.line, fmt::format("the {} {} is not a cell of {}", what, to_string(p), map.name()));
      }
    }
    if (!starts.insert(t.start).second) {
      throw InputError(source, t.line, fmt::format("the start {} is shared with an earlier agent", to_string(t.start)));
    }
    if (!goals.insert(t.goal).second) {
      throw InputError(source, t.line, fmt::format("the goal {} is shared with an earlier agent", to_string(t.goal)));
    }
  }
  return out;
}

}  // namespace afada
