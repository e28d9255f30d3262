// What the floor physically is at a moment: where a cell is plugged in and which
// cells are failed. The safety monitor judges moves by it, and the self-nav
// baseline sees its neighbours through it; the run that owns the cells fills it in.
#pragma once

#include <functional>

#include "core/ids.hpp"

namespace afada {

struct FloorTruth {
  std::function<bool(Position)> has_cell;   // a cell is plugged in here
  std::function<bool(Position)> is_failed;  // it is failed or crashed
};

}  // namespace afada
