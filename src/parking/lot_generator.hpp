// Parking lots of any size for the automated-parking application (paper §VI-B-2),
// written in the afada map format (docs/map-format.md). Four layouts
// (parking/README.md has a picture and the bay formula of each):
//
//  - one-way (the default): rows of bays on both sides of one-way aisles,
//    cross-aisles that make the traffic circulate one way, entries and exits on
//    the bottom edge;
//  - two-way: the same skeleton with every aisle and cross-aisle cell two-way;
//  - mixed: two-way aisles between one-way cross-aisles that circulate as in the
//    one-way lot;
//  - comb: two-way dead-end aisles off a two-way road along the bottom, entered at
//    its west end and left at its east end.
//
// The paper's own 4x4 demo is the hand-written parking/demo-4x4.map.
//
// The one-way layout (4 aisles, 3 bays per side, 2 entries, 2 exits):
//
//   @PPPPPPPPPP@   row 0: bays along the top cross-aisle
//   P>>>>>>>>>vP   row 1: top cross-aisle, flowing east
//   P^PPvPP^PPvP   aisles alternate up (^) and down (v), a bay on each side,
//   P^PPvPP^PPvP   bays back to back between neighbouring aisles
//   P^PPvPP^PPvP
//   P^<<<<<<<<<P   bottom cross-aisle, flowing west
//   @^PPvPP^PPv@   bottom edge: entries (^) below up aisles, exits (v) below
//                  down aisles, bays elsewhere
//
// Every cell outside the bays is one-way; where a cross-aisle meets an aisle the
// cell has two exits (an `exits` directive; the grid shows the cross-aisle's
// arrow): up aisles take traffic from the bottom cross-aisle to the top one, down
// aisles take it back, so a vehicle circles until it finds a free bay. Aisles
// longer than `block` bays are cut into blocks by intermediate cross-aisles,
// alternately flowing west and east (the first below the top one flows west),
// which shorten the circuits. Entries and exits are named entry1.. and exit1..;
// an exit cell points off the grid: that is the way out of the lot.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/grid_map.hpp"

namespace afada::parking {

enum class LotLayout : std::uint8_t { OneWay, TwoWay, Mixed, Comb };

// How vehicles reach the lot: through separate entries and exits, or through one
// two-way cell that is both (not for the one-way layout, which has no two-way cell).
enum class LotAccess : std::uint8_t { Separate, Single };

// "one-way", "two-way", "mixed", "comb"; "separate", "single".
const char* to_string(LotLayout layout);
const char* to_string(LotAccess access);
// Throw InputError ("command line: --layout diagonal: expected ...") for other words.
LotLayout parse_lot_layout(const std::string& text);
LotAccess parse_lot_access(const std::string& text);

// A lot's layout; check_lot_def says which values are allowed.
struct LotDef {
  int aisles = 2;         // aisles; one-way: even (up, down, up, ...), at least 2
  int bays_per_side = 4;  // bays along each side of every aisle (rows of bays), at least 1
  int block = 10;         // at most this many bays in a row between two cross-aisles (not comb)
  int entries = 1;        // entries on the bottom edge below the 1st, 3rd, ... aisle (comb: 1)
  int exits = 1;          // exits on the bottom edge below the 2nd, 4th, ... aisle (comb: 1)
  LotLayout layout = LotLayout::OneWay;
  LotAccess access = LotAccess::Separate;  // single: entries and exits are 1, one cell
  bool road_bays = false;                  // comb: bays along the far side of the road
};

// What a user asks for: a minimum bay count, or the aisles and bays per side, or
// a mix (the free one is chosen to reach the bay count).
struct LotRequest {
  std::optional<int> bays;           // at least this many bays in the lot
  std::optional<int> aisles;         // given: kept; else chosen
  std::optional<int> bays_per_side;  // given: kept; else chosen
  std::optional<int> block;          // given: kept (refused for comb); else LotDef's
  int entries = LotDef{}.entries;
  int exits = LotDef{}.exits;
  LotLayout layout = LotDef{}.layout;
  LotAccess access = LotDef{}.access;
  bool road_bays = LotDef{}.road_bays;
};

struct LotSize {
  int width = 0;   // grid columns: 3 per aisle
  int height = 0;  // grid rows
  int blocks = 0;  // blocks of bays between cross-aisles (comb: 1)
  int cells = 0;   // all cells
  int bays = 0;    // parking bays
};

// Throws InputError ("command line: --aisles 3: ...") for a layout that cannot be
// built, or whose grid exceeds the map format's 4096 rows or columns.
void check_lot_def(const LotDef& def);

LotSize lot_size(const LotDef& def);

// The layout for a request. With a bay count and a free dimension, the smallest
// lot that has at least that many bays: a free aisle count is the least allowed
// one (even for one-way), a free bays-per-side the least one; with both free, the
// lot whose longer side is shortest (closest to square), then the one with fewest
// cells. Throws InputError for a request that names no size, asks for what no
// layout has, or for bad values and combinations.
LotDef choose_layout(const LotRequest& request);

// The lot as afada map text: the grid, a comment with its size and the command
// that rebuilds it, the `exits` directives of the junctions, entries, exits and
// their names. The same definition gives the same bytes.
std::string lot_map_text(const LotDef& def);

// The same, read back by the map reader (so it is known to load).
GridMap generate_lot(const LotDef& def);

// "4 one-way aisles, 3 bays per side in 1 block of at most 10, 2 entries, 2 exits".
std::string lot_summary(const LotDef& def);

// "--aisles K --bays-per-side M --block B --entries E --exits X" (other layouts
// begin with "--layout L"): the options of `afada parking generate` that build
// exactly this lot.
std::string lot_options(const LotDef& def);

}  // namespace afada::parking
