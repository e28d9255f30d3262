// Internals of the lot generator (parking/lot_generator.hpp) shared by its
// layouts: the lot's geometry, where its entries and exits are, and the canvas a
// layout draws on. Not for use outside src/parking/lot_*.cpp.
#pragma once

#include <string>
#include <vector>

#include "core/ids.hpp"
#include "parking/lot_generator.hpp"

namespace afada::parking::detail {

constexpr int kMaxSide = 4096;  // the map reader's limit on rows and columns

[[noreturn]] void fail(const std::string& message);

inline bool is_comb(const LotDef& d) { return d.layout == LotLayout::Comb; }

// Blocks of bays between cross-aisles (a comb lot has one), grid columns (3 per
// aisle: bay, aisle, bay) and rows.
int blocks_of(const LotDef& d);
inline int width_of(const LotDef& d) { return 3 * d.aisles; }
int height_of(const LotDef& d);

// Column of aisle i.
inline int aisle_x(int i) { return 3 * i + 1; }

// `count` of `n` slots spread evenly (the middle one for a single pick).
std::vector<int> spread(int count, int n);

// The entry and exit cells, left to right; with single access both hold the one
// cell that is entry and exit.
struct LotPortCells {
  std::vector<Position> entries;
  std::vector<Position> exits;
};
LotPortCells port_cells(const LotDef& d);

// The grid being drawn: all bays at first, one character per slot, plus the
// `exits` directives of cells whose exits no character shows.
class LotCanvas {
 public:
  explicit LotCanvas(const LotDef& def);

  void put(Position p, char glyph) { rows_[static_cast<std::size_t>(p.y)][static_cast<std::size_t>(p.x)] = glyph; }
  // A one-way cell: a single exit shows as its arrow; a junction (two exits or
  // more) as the arrow of `flow`, with an `exits` directive.
  void set_exits(Position p, DirectionSet exits, Direction flow);

  // The map text: header, grid, comments, directives, entries, exits, names.
  std::string text() const;

 private:
  const LotDef& def_;
  std::vector<std::string> rows_;
  std::string junctions_;  // `exits` directives in drawing order
};

// The lots with aisles between cross-aisles (one-way, two-way, mixed), in
// lot_aisles.cpp, and the comb, in lot_comb.cpp.
std::string draw_aisle_lot(const LotDef& def);
std::string draw_comb_lot(const LotDef& def);

}  // namespace afada::parking::detail
