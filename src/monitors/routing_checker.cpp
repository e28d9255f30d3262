#include "monitors/routing_checker.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/topology.hpp"

namespace afada {

namespace {
// The stored encodings of next_i, as documented in cells/routing_table.hpp.
constexpr std::uint8_t kStoredSelf = 4;
constexpr std::uint8_t kStoredNone = 0xFF;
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
  live_diameter_ = 0;
  for (std::size_t r = 0; r < live_cells_.size(); ++r) {
    const auto d = topo.distances_from(live_cells_[r]);
    std::uint16_t* row = &expected_[r * n];
    for (std::size_t k = 0; k < n; ++k) {
      if (d[k] < 0) continue;
      live_diameter_ = std::max(live_diameter_, d[k]);
      if (d[k] <= max_diameter_) row[k] = static_cast<std::uint16_t>(d[k]);
    }
  }
}

int RoutingChecker::expected(CellId from, CellId to) const {
  const std::int64_t r = row_of_[from.value];
  if (r < 0) return -1;
  const std::uint16_t e = expected_[static_cast<std::size_t>(r) * map_.slot_count() + to.value];
  return e == kUnreachable ? -1 : e;
}

std::optional<std::string> RoutingChecker::find_error(CellId cell, const std::vector<std::uint16_t>& dist,
                                                      const std::vector<std::uint8_t>& next) const {
  const std::int64_t r = row_of_[cell.value];
  if (r < 0) return fmt::format("cell {} is not live", to_string(map_.position_of(cell)));
  const std::size_t n = map_.slot_count();
  const std::uint16_t* row = &expected_[static_cast<std::size_t>(r) * n];
  const Position here = map_.position_of(cell);
  auto where = [&](std::size_t k) { return to_string(map_.position_of(CellId{static_cast<std::uint32_t>(k)})); };
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint16_t want = row[k];
    if (dist[k] != want) {
      return fmt::format("dist{}[{}] = {}, expected {}", to_string(here), where(k),
                         dist[k] == kStoredAbsent ? std::string("absent") : std::to_string(dist[k]),
                         want == kUnreachable ? std::string("absent") : std::to_string(want));
    }
    if (want == kUnreachable) continue;
    if (k == cell.value) {
      if (next[k] != kStoredSelf) return fmt::format("next{}[self] is not the cell itself", to_string(here));
      continue;
    }
    if (next[k] == kStoredNone || next[k] >= kPortCount) {
      return fmt::format("next{}[{}] names no neighbour", to_string(here), where(k));
    }
    const auto d = static_cast<Direction>(next[k]);
    const Position hop = step(here, d);
    const std::int64_t hr = map_.inside(hop) ? row_of_[map_.id_of(hop).value] : -1;
    const bool legal = hr >= 0 && GridMap::move_allowed(map_.spec_for_added_cell(here),
                                                        map_.spec_for_added_cell(hop), d);
    if (!legal || expected_[static_cast<std::size_t>(hr) * n + k] != want - 1) {
      return fmt::format("next{}[{}] = {} does not lead one hop closer", to_string(here), where(k), to_string(hop));
    }
  }
  return std::nullopt;
}

}  // namespace afada
