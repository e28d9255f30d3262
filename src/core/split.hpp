// A line cut at every separator: "a,,b," gives "a", "", "b", "" (CSV rows without
// quoting, "FROM:TO:STEP" options).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace afada {

inline std::vector<std::string> split(std::string_view text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t at = text.find(sep); at != std::string_view::npos; at = text.find(sep, start)) {
    parts.emplace_back(text.substr(start, at - start));
    start = at + 1;
  }
  parts.emplace_back(text.substr(start));
  return parts;
}

}  // namespace afada
