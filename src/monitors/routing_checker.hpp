// Ground truth for routing, independent of the routing code: BFS distances on the
// live move graph (Boost.Graph), truncated at D as Algorithm 1 keeps no entry for a
// cell more than D hops away, and a verdict on one cell's tables:
//   dist_i[k] = bfs(i, k) for every key k (absent where bfs is undefined or > D), and
//   next_i[k] is a live neighbour j with i -> j allowed and bfs(j, k) = bfs(i, k) - 1
//   (the paper's next-hop property, checked against ground truth, not j's table).
// The keys are every cell id, or only the destinations of destination-restricted
// tables (docs/routing.md), for which every other id must be absent. One BFS over
// the reversed moves per live key gives bfs(., k) for every cell at once.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/grid_map.hpp"

namespace afada {

class RoutingChecker {
 public:
  // `destinations`: the keys, if not every cell id (CellNetworkParams::destinations).
  RoutingChecker(const GridMap& map, std::uint16_t max_diameter,
                 const std::optional<std::vector<CellId>>& destinations = std::nullopt);

  // Recomputes ground truth for the cells marked live (indexed by CellId).
  void set_live_cells(const std::vector<bool>& live);

  // One entry: dist_i[k] and next_i[k] (encodings of cells/routing_table.hpp).
  bool entry_ok(CellId cell, std::uint32_t k, std::uint16_t dist, std::uint8_t next) const;
  // Why a cell's tables (by cell id) are wrong, or nullopt when they are right.
  std::optional<std::string> find_error(CellId cell, const std::vector<std::uint16_t>& dist,
                                        const std::vector<std::uint8_t>& next) const;
  bool is_correct(CellId cell, const std::vector<std::uint16_t>& dist, const std::vector<std::uint8_t>& next) const {
    return !find_error(cell, dist, next).has_value();
  }

  // Truth for one pair: hops, or -1 when unreachable / beyond D / not live / not a key.
  int expected(CellId from, CellId to) const;
  const std::vector<CellId>& live_cells() const { return live_cells_; }
  // Untruncated: the longest shortest route between live cells, or with
  // restricted keys the longest from a live cell to a live key.
  int live_diameter() const { return live_diameter_; }

 private:
  static constexpr std::uint16_t kUnreachable = 0xFFFF;
  const GridMap& map_;
  std::uint16_t max_diameter_;
  std::optional<std::vector<CellId>> destinations_;
  std::vector<bool> live_;
  std::vector<CellId> live_cells_;
  std::optional<std::string> describe(CellId cell, std::uint32_t k, std::uint16_t dist, std::uint8_t next) const;

  std::vector<std::int64_t> key_row_;    // CellId -> row in expected_, -1 unless a live key
  std::vector<std::int64_t> hop_cell_;   // CellId * 4 + port -> the live neighbour a move reaches, or -1
  std::vector<std::uint16_t> expected_;  // row * slot_count + CellId: hops from that cell to the row's key
  int live_diameter_ = 0;
};

}  // namespace afada
