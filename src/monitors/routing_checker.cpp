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

RoutingChecker::RoutingChecker(const GridMap& map, std::uint16_t max_diameter,
                               const std::optional<std::vector<CellId>>& destinations)
    : map_(map), max_diameter_(max_diameter), destinations_(destinations),
      live_(map.slot_count(), false),
      key_row_(map.slot_count(), -1) {}

void RoutingChecker::set_live_cells(const std::vector<bool>& live) {
  live_ = live;
  const std::size_t n = map_.slot_count();
  const Topology topo(map_, live);
  live_cells_.clear();
  for (std::size_t v = 0; v < topo.vertex_count(); ++v) live_cells_.push_back(topo.cell_of(v));
  hop_cell_.assign(n * kPortCount, -1);
  for (const CellId c : live_cells_) {
    const Position here = map_.position_of(c);
    for (Direction d : kDirections) {
      const Position hop = step(here, d);
      if (!map_.inside(hop) || topo.vertex_of(map_.id_of(hop)) < 0) continue;
      if (GridMap::move_allowed(map_.spec_for_added_cell(here), map_.spec_for_added_cell(hop), d)) {
        hop_cell_[c.value * kPortCount + index(d)] = map_.id_of(hop).value;
      }
    }
  }
  // The live keys, in id order: every live cell, or the live destinations.
  std::vector<CellId> keys;
  if (destinations_) {
    for (const CellId k : *destinations_) {
      if (topo.vertex_of(k) >= 0) keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end(), [](CellId a, CellId b) { return a.value < b.value; });
    keys.erase(std::unique(keys.begin(), keys.end(), [](CellId a, CellId b) { return a.value == b.value; }),
               keys.end());
  } else {
    keys = live_cells_;
  }
  key_row_.assign(n, -1);
  expected_.assign(keys.size() * n, kUnreachable);
  // One BFS over the reversed moves per key, into buffers reused from key to key:
  // the ground truth of a large floor is computed in seconds, not minutes.
  live_diameter_ = 0;
  std::vector<std::int32_t> hop(topo.vertex_count());
  std::vector<std::uint32_t> queue(topo.vertex_count());
  for (std::size_t r = 0; r < keys.size(); ++r) {
    key_row_[keys[r].value] = static_cast<std::int64_t>(r);
    const auto target = static_cast<std::uint32_t>(topo.vertex_of(keys[r]));
    live_diameter_ = std::max(live_diameter_, topo.hops_to_vertex(target, hop, queue));
    std::uint16_t* row = &expected_[r * n];
    for (std::size_t v = 0; v < hop.size(); ++v) {
      if (hop[v] >= 0 && hop[v] <= max_diameter_) row[topo.cell_of(v).value] = static_cast<std::uint16_t>(hop[v]);
    }
  }
}

int RoutingChecker::expected(CellId from, CellId to) const {
  const std::int64_t r = key_row_[to.value];
  if (r < 0 || !live_[from.value]) return -1;
  const std::uint16_t e = expected_[static_cast<std::size_t>(r) * map_.slot_count() + from.value];
  return e == kUnreachable ? -1 : e;
}

bool RoutingChecker::entry_ok(CellId cell, std::uint32_t k, std::uint16_t dist, std::uint8_t next) const {
  if (!live_[cell.value]) return false;
  const std::int64_t r = key_row_[k];
  if (r < 0) return dist == kUnreachable;  // a key that is not live, or no key at all
  const std::uint16_t* row = &expected_[static_cast<std::size_t>(r) * map_.slot_count()];
  const std::uint16_t want = row[cell.value];
  if (dist != want) return false;
  if (want == kUnreachable) return true;
  if (k == cell.value) return next == kStoredSelf;
  if (next >= kPortCount) return false;
  const std::int64_t j = hop_cell_[cell.value * kPortCount + next];
  return j >= 0 && row[static_cast<std::size_t>(j)] == want - 1;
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
  if (!live_[cell.value]) return fmt::format("cell {} is not live", to_string(map_.position_of(cell)));
  for (std::uint32_t k = 0; k < map_.slot_count(); ++k) {
    if (!entry_ok(cell, k, dist[k], next[k])) return describe(cell, k, dist[k], next[k]);
  }
  return std::nullopt;
}

}  // namespace afada
