// The comb lot: two-way dead-end aisles off a two-way road along the bottom
// (parking/README.md, "Comb").
#include "parking/lot_layouts.hpp"

namespace afada::parking::detail {

std::string draw_comb_lot(const LotDef& def) {
  LotCanvas canvas(def);
  const int width = width_of(def);
  const int road = def.bays_per_side;  // the road's row, below the aisles
  for (int y = 0; y < road; ++y) {
    for (int i = 0; i < def.aisles; ++i) canvas.put({aisle_x(i), y}, '.');
  }
  for (int x = 0; x < width; ++x) canvas.put({x, road}, '.');
  if (def.road_bays) {
    // Bays beyond the road wherever it has no entry or exit: none below its ends
    // but the east end of a lot reached through its west end only.
    canvas.put({0, road + 1}, '@');
    if (def.access == LotAccess::Separate) canvas.put({width - 1, road + 1}, '@');
  }
  return canvas.text();
}

}  // namespace afada::parking::detail
