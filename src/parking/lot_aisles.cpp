// The lots whose aisles run between cross-aisles: one-way, two-way and mixed
// (parking/README.md, "The layout of a generated lot" and the sections after it).
#include <algorithm>

#include "parking/lot_layouts.hpp"

namespace afada::parking::detail {

namespace {

class AisleLot {
 public:
  explicit AisleLot(const LotDef& def) : def_(def), canvas_(def), height_(height_of(def)), ports_(port_cells(def)) {}

  std::string draw() {
    const int right = width_of(def_) - 1;
    for (Position corner : {Position{0, 0}, Position{right, 0}, Position{0, height_ - 1}, Position{right, height_ - 1}})
      canvas_.put(corner, '@');
    draw_cross_aisle(1, Direction::East);
    int y = 2;
    const int blocks = blocks_of(def_);
    for (int b = 0; b < blocks; ++b) {
      // Blocks as even as possible: the first bays_per_side % blocks get one more row.
      const int rows = def_.bays_per_side / blocks + (b < def_.bays_per_side % blocks ? 1 : 0);
      for (int r = 0; r < rows; ++r, ++y) draw_aisle_row(y);
      if (b + 1 < blocks) draw_cross_aisle(y++, b % 2 == 0 ? Direction::West : Direction::East);
    }
    draw_bottom_edge();
    draw_cross_aisle(y, Direction::West);
    return canvas_.text();
  }

 private:
  bool one_way() const { return def_.layout == LotLayout::OneWay; }

  // Whether the bottom cross-aisle leads south into the bottom edge at column x:
  // into an exit, or into the one cell that is entry and exit.
  bool leaves_south(int x) const {
    return std::any_of(ports_.exits.begin(), ports_.exits.end(), [x](Position p) { return p.x == x; });
  }

  void draw_aisle_row(int y) {
    for (int i = 0; i < def_.aisles; ++i) canvas_.put({aisle_x(i), y}, one_way() ? (i % 2 == 0 ? '^' : 'v') : '.');
  }

  // A cross-aisle at row y from the first aisle's column to the last's; its two
  // end slots stay bays. Two-way: ordinary cells. Else it flows `flow` (East or
  // West) and where it meets an aisle the cell also lets traffic into the aisle:
  // the one-way lot's up aisles north, its down aisles south; the mixed lot's
  // two-way aisles both ways.
  void draw_cross_aisle(int y, Direction flow) {
    const bool top = y == 1;
    const bool bottom = y == height_ - 2;
    const int first = aisle_x(0);
    const int last = aisle_x(def_.aisles - 1);
    for (int x = first; x <= last; ++x) {
      if (def_.layout == LotLayout::TwoWay) {
        canvas_.put({x, y}, '.');
        continue;
      }
      DirectionSet exits;
      const bool row_ends_here = flow == Direction::East ? x == last : x == first;
      if (!row_ends_here) exits.insert(flow);
      if ((x - 1) % 3 == 0) {
        const bool up = !one_way() || ((x - 1) / 3) % 2 == 0;
        const bool down = !one_way() || !up;
        if (up && !top) exits.insert(Direction::North);
        if (down && (!bottom || leaves_south(x))) exits.insert(Direction::South);
      }
      canvas_.set_exits({x, y}, exits, flow);
    }
  }

  // Entries below up aisles and exits below down aisles as one-way cells (the
  // exit pointing off the grid: the way out); in the two-way lot, and for the
  // one cell that is entry and exit, ordinary cells (whose south side is the way
  // in and out). The rest of the edge is bays.
  void draw_bottom_edge() {
    const bool two_way = def_.layout == LotLayout::TwoWay || def_.access == LotAccess::Single;
    for (Position p : ports_.entries) canvas_.put(p, two_way ? '.' : '^');
    for (Position p : ports_.exits) canvas_.put(p, two_way ? '.' : 'v');
  }

  const LotDef& def_;
  LotCanvas canvas_;
  int height_;
  LotPortCells ports_;
};

}  // namespace

std::string draw_aisle_lot(const LotDef& def) { return AisleLot(def).draw(); }

}  // namespace afada::parking::detail
