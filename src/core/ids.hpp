// Cell addressing: grid positions (x = column from the left, y = row from the top,
// both from 0, as in movingai), compass directions, and the dense CellId used as a
// routing-table key.
#pragma once

#include <array>
#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace afada {

struct Position {
  int x = 0;
  int y = 0;
  friend auto operator<=>(const Position&, const Position&) = default;
};

std::string to_string(Position p);  // "(x,y)"

// The four ports of a cell, in the fixed order in which Algorithm 1 visits its
// neighbours (so ties between equally short routes break the same way every run).
enum class Direction : std::uint8_t { North = 0, East = 1, South = 2, West = 3 };
inline constexpr std::array<Direction, 4> kDirections{Direction::North, Direction::East, Direction::South,
                                                      Direction::West};
inline constexpr std::size_t kPortCount = 4;

constexpr std::size_t index(Direction d) { return static_cast<std::size_t>(d); }
constexpr Direction opposite(Direction d) { return static_cast<Direction>((static_cast<unsigned>(d) + 2U) % 4U); }
constexpr Position step(Position p, Direction d) {
  switch (d) {
    case Direction::North: return {p.x, p.y - 1};
    case Direction::East: return {p.x + 1, p.y};
    case Direction::South: return {p.x, p.y + 1};
    case Direction::West: return {p.x - 1, p.y};
  }
  return p;
}
char direction_letter(Direction d);  // 'N', 'E', 'S', 'W'
std::optional<Direction> direction_from_letter(char c);

// A set of directions as a 4-bit mask (bit i = kDirections[i]).
class DirectionSet {
 public:
  constexpr DirectionSet() = default;
  static constexpr DirectionSet all() { return DirectionSet(0xF); }
  static constexpr DirectionSet only(Direction d) { return DirectionSet(bit(d)); }
  constexpr bool contains(Direction d) const { return (bits_ & bit(d)) != 0; }
  constexpr void insert(Direction d) { bits_ = static_cast<std::uint8_t>(bits_ | bit(d)); }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr std::uint8_t bits() const { return bits_; }
  std::string letters() const;  // e.g. "NE", "-" when empty
  friend constexpr bool operator==(DirectionSet, DirectionSet) = default;

 private:
  constexpr explicit DirectionSet(std::uint8_t b) : bits_(b) {}
  static constexpr std::uint8_t bit(Direction d) { return static_cast<std::uint8_t>(1U << static_cast<unsigned>(d)); }
  std::uint8_t bits_ = 0;
};

// Dense identifier of a grid slot: y * width + x. Routing tables are arrays indexed
// by it; slots that hold no cell are ids "that do not exist".
struct CellId {
  std::uint32_t value = 0;
  friend auto operator<=>(const CellId&, const CellId&) = default;
};

// A vehicle (robot, car) of a run, dense from 0.
struct VehicleId {
  std::uint32_t value = 0;
  friend auto operator<=>(const VehicleId&, const VehicleId&) = default;
};
std::string to_string(VehicleId v);  // "v3"

}  // namespace afada
