// The layers of src/ point one way (docs/architecture.md, "Layers"): a file may
// include its own folder's headers and those of the layers below it, never one
// above. Read from the tree itself, so a new upward include fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace afada {
namespace {

namespace fs = std::filesystem;

// From the bottom up; the same order as docs/architecture.md and src/CMakeLists.txt.
const std::vector<std::string> kLayers = {"core",       "stats", "worlds",  "cells",       "vehicles", "monitors",
                                          "sumo_files", "sim",   "parking", "experiments", "sumo",     "app"};

std::optional<std::size_t> layer_of(const std::string& folder) {
  const auto it = std::find(kLayers.begin(), kLayers.end(), folder);
  if (it == kLayers.end()) return std::nullopt;
  return static_cast<std::size_t>(it - kLayers.begin());
}

struct Include {
  std::string file;    // relative to src/, e.g. "sim/scenario.hpp"
  int line = 0;        // 1-based
  std::string target;  // as written, e.g. "cells/cell_network.hpp"
};

// What is wrong with `includes`, one message each: a file outside every layer, an
// include of a folder that is no layer, or one of a layer above the file's.
std::vector<std::string> judge(const std::vector<Include>& includes) {
  std::vector<std::string> wrong;
  for (const Include& inc : includes) {
    const std::string where = "src/" + inc.file + ":" + std::to_string(inc.line) + ": \"" + inc.target + "\"";
    const auto from = layer_of(inc.file.substr(0, inc.file.find('/')));
    const auto slash = inc.target.find('/');
    if (slash == std::string::npos) continue;  // a header beside the file
    const auto to = layer_of(inc.target.substr(0, slash));
    if (!from) {
      wrong.push_back(where + ": the file's folder is no layer");
    } else if (!to) {
      wrong.push_back(where + ": no layer holds this folder");
    } else if (*to > *from) {
      wrong.push_back(where + ": " + kLayers[*to] + " is above " + kLayers[*from]);
    }
  }
  return wrong;
}

// Text after `s`'s leading blanks and `word`, or nullopt if `s` does not start so
// (no std::regex here: GCC 12 warns inside <regex> under ASan).
std::optional<std::string_view> after(std::string_view s, std::string_view word) {
  const std::size_t at = s.find_first_not_of(" \t");
  if (at == std::string_view::npos || s.substr(at, word.size()) != word) return std::nullopt;
  return s.substr(at + word.size());
}

// The header named by a line `#include "x/y.hpp"` (blanks allowed around `#`).
std::optional<std::string> quoted_include(std::string_view line) {
  auto rest = after(line, "#");
  if (rest) rest = after(*rest, "include");
  if (rest) rest = after(*rest, "\"");
  if (!rest) return std::nullopt;
  const std::size_t end = rest->find('"');
  if (end == std::string_view::npos || end == 0) return std::nullopt;
  return std::string(rest->substr(0, end));
}

// Every `#include "..."` of every .hpp and .cpp under `src`.
std::vector<Include> includes_of(const fs::path& src) {
  std::vector<Include> out;
  for (const auto& entry : fs::recursive_directory_iterator(src)) {
    const fs::path& p = entry.path();
    if (!entry.is_regular_file() || (p.extension() != ".hpp" && p.extension() != ".cpp")) continue;
    std::ifstream in(p);
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
      ++line;
      if (auto target = quoted_include(text)) out.push_back({fs::relative(p, src).generic_string(), line, *target});
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(Layers, JudgeAcceptsOwnFolderAndLayersBelow) {
  EXPECT_TRUE(judge({{"sim/scenario.hpp", 3, "sim/demand.hpp"},
                     {"sim/scenario.hpp", 4, "cells/cell_network.hpp"},
                     {"app/main.cpp", 1, "core/input_error.hpp"},
                     {"sumo/sumo_world.cpp", 2, "sumo_files/sumo_network.hpp"},
                     {"experiments/paper_summary.cpp", 5, "local.hpp"}})
                  .empty());
}

TEST(Layers, JudgeRejectsAnUpwardInclude) {
  const auto wrong = judge({{"parking/capacity_study.hpp", 20, "experiments/paper_experiment.hpp"},
                            {"vehicles/self_nav_vehicle.hpp", 22, "monitors/safety_monitor.hpp"},
                            {"core/grid_map.hpp", 1, "core/ids.hpp"}});
  ASSERT_EQ(wrong.size(), 2U) << joined(wrong);
  EXPECT_EQ(wrong[0],
            "src/parking/capacity_study.hpp:20: \"experiments/paper_experiment.hpp\": experiments is above parking");
  EXPECT_EQ(wrong[1], "src/vehicles/self_nav_vehicle.hpp:22: \"monitors/safety_monitor.hpp\": monitors is above vehicles");
}

TEST(Layers, JudgeRejectsFoldersOutsideTheTable) {
  const auto wrong = judge({{"newfolder/x.cpp", 1, "core/ids.hpp"}, {"sim/x.cpp", 2, "newfolder/x.hpp"}});
  ASSERT_EQ(wrong.size(), 2U) << joined(wrong);
  EXPECT_NE(wrong[0].find("the file's folder is no layer"), std::string::npos);
  EXPECT_NE(wrong[1].find("no layer holds this folder"), std::string::npos);
}

TEST(Layers, EveryIncludeOfTheTreePointsDown) {
  const fs::path src = fs::path(AFADA_SOURCE_DIR) / "src";
  const std::vector<Include> includes = includes_of(src);
  ASSERT_GT(includes.size(), 100U) << "read no includes from " << src;
  EXPECT_EQ(joined(judge(includes)), "");
}

TEST(Layers, EveryFolderOfTheTreeIsALayer) {
  for (const auto& entry : fs::directory_iterator(fs::path(AFADA_SOURCE_DIR) / "src")) {
    if (entry.is_directory()) {
      EXPECT_TRUE(layer_of(entry.path().filename().string())) << entry.path();
    }
  }
}

// docs/architecture.md's table lists the layers in the same order: rows
// "| n | `folder/` | ...", n from 0.
TEST(Layers, TheArchitecturePageHasTheSameTable) {
  std::ifstream in(fs::path(AFADA_SOURCE_DIR) / "docs" / "architecture.md");
  ASSERT_TRUE(in) << "no docs/architecture.md";
  std::vector<std::string> listed;
  std::string text;
  while (std::getline(in, text)) {
    // "| 3 | `cells/` | ..."
    auto rest = after(text, "|");
    if (!rest) continue;
    const std::size_t digits = rest->find_first_not_of(" ");
    const std::size_t bar = rest->find('|');
    if (digits == std::string_view::npos || bar == std::string_view::npos || digits >= bar) continue;
    std::string number(rest->substr(digits, bar - digits));
    while (!number.empty() && number.back() == ' ') number.pop_back();
    if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) continue;
    auto folder = after(rest->substr(bar + 1), "`");
    if (!folder) continue;
    const std::size_t slash = folder->find("/`");
    if (slash == std::string_view::npos) continue;
    EXPECT_EQ(std::stoul(number), listed.size()) << text;
    listed.push_back(std::string(folder->substr(0, slash)));
  }
  EXPECT_EQ(listed, kLayers);
}

}  // namespace
}  // namespace afada
