// Random afada maps for property tests, written as text and read by the real parser.
#pragma once

#include <string>

#include "core/grid_map.hpp"
#include "core/rng.hpp"

namespace afada::testing {

// `blocked` and `one_way` are probabilities per slot; one-way cells point anywhere.
inline GridMap random_map(std::uint64_t seed, int width, int height, double blocked, double one_way) {
  Rng rng(seed, StreamPurpose::RandomMap);
  std::string text = "type afada\nheight " + std::to_string(height) + "\nwidth " + std::to_string(width) + "\nmap\n";
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (rng.bernoulli(blocked)) {
        text += '@';
      } else if (rng.bernoulli(one_way)) {
        text += "^>v<"[rng.below(4)];
      } else {
        text += '.';
      }
    }
    text += '\n';
  }
  return GridMap::parse(text, "random-" + std::to_string(seed));
}

}  // namespace afada::testing
