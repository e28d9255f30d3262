// Reading SUMO's own XML files in tests, one element per line as SUMO writes them:
// the value of an attribute on a line. (std::regex would do, but GCC 12 warns
// about its internals under the sanitizer build.)
#pragma once

#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace afada::testing {

// The value of `name="..."` on `line`, if the line has it.
inline std::optional<std::string> attribute(const std::string& line, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = line.find(key);
  if (at == std::string::npos) return std::nullopt;
  const auto begin = at + key.size();
  const auto end = line.find('"', begin);
  if (end == std::string::npos) return std::nullopt;
  return line.substr(begin, end - begin);
}

// The lines of `xml` that open element `tag` (e.g. "lane" for "<lane ...").
inline std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  std::istringstream lines(xml);
  for (std::string line; std::getline(lines, line);) {
    const auto first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, tag.size() + 2, "<" + tag + " ") == 0) out.push_back(line);
  }
  return out;
}

}  // namespace afada::testing
