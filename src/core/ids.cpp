#include "core/ids.hpp"

#include <fmt/format.h>

namespace afada {

std::string to_string(Position p) { return fmt::format("({},{})", p.x, p.y); }
std::string to_string(VehicleId v) { return fmt::format("v{}", v.value); }

char direction_letter(Direction d) {
  static constexpr std::array<char, 4> kLetters{'N', 'E', 'S', 'W'};
  return kLetters[index(d)];
}

std::optional<Direction> direction_from_letter(char c) {
  switch (c) {
    case 'N': return Direction::North;
    case 'E': return Direction::East;
    case 'S': return Direction::South;
    case 'W': return Direction::West;
    default: return std::nullopt;
  }
}

std::string DirectionSet::letters() const {
  std::string out;
  for (Direction d : kDirections) {
    if (contains(d)) out += direction_letter(d);
  }
  return out.empty() ? "-" : out;
}

}  // namespace afada
