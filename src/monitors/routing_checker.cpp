#include "monitors/routing_checker.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/topology.hpp"

namespace afada {

namespace {
// The stored encodings of next_i, as documented in cells/routing_table.hpp.
constexpr std::uint8_t kStoredSelf = 4;
constexpr std::uint16_t kStoredAbsent = 0xFFFF;
}  // namespace

RoutingChecker::RoutingChecker(const GridMap& map, std::uint16_t max_diameter)
    : map_(map), max_diameter_(max_diameter), row_of_(map.slot_count(), -1) {}

void RoutingChecker::set_live_cells(const std::vector<bool>& live) {
  live_ = live;
  const std::size_t n = map_.slot_count();
  const Topology topo(map_, live);
  live_cells_.clear();
  row_of_.assign(n, -1);
  for (std::size_t v = 0; v < topo.vertex_count(); ++v) {
    row_of_[topo.cell_of(v).value] = static_cast<std::int64_t>(live_cells_.size());
    live_cells_.push_back(topo.cell_of(v));
  }
  expected_.assign(live_cells_.size() * n, kUnreachable);
  hop_row_.assign(live_cells_.size() * kPortCount, -1);
  for (std::size_t r = 0; r < live_cells_.size(); ++r) {
    const Position here = map_.position_of(live_cells_[r]);
    for (Direction d : kDirections) {
      const Position hop = step(here, d);
      if (!map_.inside(hop)) continue;
      const std::int64_t hr = row_of_[map_.id_of(hop).value];
      if (hr >= 0 && GridMap::move_allowed(map_.spec_for_added_cell(here), map_.spec_for_added_cell(hop), d)) {
        hop_row_[r * kPortCount + index(d)] = hr;
      }
    }
  }
  // Row r is vertex r (both in slot order). One BFS per row over the live cells
  // only, into buffers reused from row to row: the ground truth of a large floor
  // is computed in seconds, not minutes.
  live_diameter_ = 0;
  std::vector<std::int32_t> hop(topo.vertex_count());
  std::vector<std::uint32_t> queue(topo.vertex_count());
  for (std::size_t r = 0; r < live_cells_.size(); ++r) {
    live_diameter_ = std::max(live_diameter_, topo.hops_from_vertex(static_cast<std::uint32_t>(r), hop, queue));
    std::uint16_t* row = &expected_[r * n];
    for (std::size_t v = 0; v < hop.size(); ++v) {
      if (hop[v] >= 0 && hop[v] <= max_diameter_) row[live_cells_[v].value] = static_cast<std::uint16_t>(hop[v]);
    }
  }
}

int RoutingChecker::expected(CellId from, CellId to) const {
  const std::int64_t r = row_of_[from.value];
  if (r < 0) return -1;
  const std::uint16_t e = expected_[static_cast<std::size_t>(r) * map_.slot_count() + to.value];
  return e == kUnreachable ? -1 : e;
}

bool RoutingChecker::entry_ok(CellId cell, std::uint32_t k, std::uint16_t dist, std::uint8_t next) const {
  const std::int64_t r = row_of_[cell.value];
  if (r < 0) return false;
  const std::size_t n = map_.slot_count();
  const std::uint16_t want = expected_[static_cast<std::size_t>(r) * n + k];
  if (dist != want) return false;
  if (want == kUnreachable) return true;
  if (k == cell.value) return next == kStoredSelf;
  if (next >= kPortCount) return false;
  const std::int64_t hr = hop_row_[static_cast<std::size_t>(r) * kPortCount + next];
  return hr >= 0 && expected_[static_cast<std::size_t>(hr) * n + k] == want - 1;
}

std::optional<std::string> RoutingChecker::describe(CellId cell, std::uint32_t k, std::uint16_t dist,
                                                    std::uint8_t next) const {
  const Position here = map_.position_of(cell);
  const std::string where = to_string(map_.position_of(CellId{k}));
  const int want = expected(cell, CellId{k});
  auto text = [](int v) { return v < 0 ? std::string("absent") : std::to_string(v); };
  if ((dist == kStoredAbsent ? -1 : dist) != want) {
    return fmt::format("dist{}[{}] = {}, expected {}", to_string(here), where, text(dist == kStoredAbsent ? -1 : dist),
                       text(want));
  }
  if (k == cell.value) return fmt::format("next{}[self] is not the cell itself", to_string(here));
  if (next >= kPortCount) return fmt::format("next{}[{}] names no neighbour", to_string(here), where);
  return fmt::format("next{}[{}] = {} does not lead one hop closer", to_string(here), where,
                     to_string(step(here, static_cast<Direction>(next))));
}

std::optional<std::string> RoutingChecker::find_error(CellId cell, const std::vector<std::uint16_t>& dist,
                                                      const std::vector<std::uint8_t>& next) const {
  if (row_of_[cell.value] < 0) return fmt::format("cell {} is not live", to_string(map_.position_of(cell)));
  for (std::uint32_t k = 0; k < map_.slot_count(); ++k) {
    if (!entry_ok(cell, k, dist[k], next[k])) return describe(cell, k, dist[k], next[k]);
  }
  return std::nullopt;
}

}  // namespace afada
