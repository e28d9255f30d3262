// The typed reading of a scenario file's YAML nodes (docs/scenario-format.md), shared
// by the readers of its sections (sim/scenario.cpp, sim/scenario_parking.cpp):
// every error names the file and the line, and an unknown key is an error.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <set>
#include <string>

#include "core/grid_map.hpp"
#include "core/input_error.hpp"
#include "sim/scenario.hpp"

namespace afada {

// Reads typed fields out of YAML nodes; every error names the file and the line.
class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    throw InputError(source_, n.Mark().line >= 0 ? n.Mark().line + 1 : 0, what);
  }

  // A mapping whose keys must all be among `allowed` (typos are errors, not defaults).
  void check_keys(const YAML::Node& n, const char* where, std::initializer_list<const char*> allowed) const {
    if (!n.IsMap()) fail(n, fmt::format("{}: expected a mapping (key: value lines)", where));
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const auto key = kv.first.as<std::string>();
      if (!seen.insert(key).second) fail(kv.first, fmt::format("{}: '{}' is given twice", where, key));
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
        fail(kv.first, fmt::format("{}: unknown key '{}' (expected one of: {})", where, key, list));
      }
    }
  }

  double number(const YAML::Node& n, const char* key, double lo, double hi) const {
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, fmt::format("{}: expected a number", key));
    }
    if (!std::isfinite(v) || v < lo || v > hi) fail(n, fmt::format("{}: expected a number in [{}, {}]", key, lo, hi));
    return v;
  }
  void number_into(const YAML::Node& parent, const char* key, double& out, double lo, double hi) const {
    if (const YAML::Node n = parent[key]) out = number(n, key, lo, hi);
  }
  template <class Int>
  void integer_into(const YAML::Node& parent, const char* key, Int& out, long long lo, long long hi) const {
    const YAML::Node n = parent[key];
    if (!n) return;
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(n, fmt::format("{}: expected a whole number", key));
    }
    if (v < lo || v > hi) fail(n, fmt::format("{}: expected a whole number in [{}, {}]", key, lo, hi));
    out = static_cast<Int>(v);
  }
  std::string text(const YAML::Node& n, const char* key) const {
    if (!n.IsScalar()) fail(n, fmt::format("{}: expected a word or a string", key));
    return n.as<std::string>();
  }
  bool boolean(const YAML::Node& n, const char* key) const {
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, fmt::format("{}: expected true or false", key));
    }
  }
  template <class T>
  T choice(const YAML::Node& n, const char* key, const std::map<std::string, T>& options) const {
    const std::string v = text(n, key);
    const auto it = options.find(v);
    if (it == options.end()) {
      std::string list;
      for (const auto& [k, _] : options) list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
      fail(n, fmt::format("{}: '{}' is not one of: {}", key, v, list));
    }
    return it->second;
  }
  // A cell: [x, y] or the name of a named cell of the map.
  Position cell(const YAML::Node& n, const char* key, const GridMap& map) const {
    Position p;
    if (n.IsScalar()) {
      const auto name = n.as<std::string>();
      const auto q = map.named(name);
      if (!q) fail(n, fmt::format("{}: the map has no cell named '{}'", key, name));
      p = *q;
    } else if (n.IsSequence() && n.size() == 2) {
      p.x = static_cast<int>(number(n[0], key, 0, 1e6));
      p.y = static_cast<int>(number(n[1], key, 0, 1e6));
      if (n[0].as<double>() != p.x || n[1].as<double>() != p.y) fail(n, fmt::format("{}: expected whole x and y", key));
    } else {
      fail(n, fmt::format("{}: expected [x, y] or a cell name", key));
    }
    if (!map.inside(p))
      fail(n, fmt::format("{}: {} is outside the {}x{} map", key, to_string(p), map.width(), map.height()));
    return p;
  }

 private:
  std::string source_;
};

// The `parking:` section: a lot's demand and the vehicles drawn from it
// (sim/scenario_parking.cpp). Paths are relative to `base`.
void read_parking(const YamlReader& r, const YAML::Node& n, Scenario& s, const std::filesystem::path& base);

}  // namespace afada
