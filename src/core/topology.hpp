// The move graph over the cells that are present: a Boost.Graph directed graph with
// an edge i -> j for every move GridMap::move_allowed allows. Used for ground truth
// (BFS distances, diameter), never by the cells themselves.
#pragma once

#include <boost/graph/adjacency_list.hpp>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/grid_map.hpp"

namespace afada {

using MoveGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;

// Size figures of a map's own cells, computed once per run.
struct MapStats {
  std::size_t cells = 0;
  std::size_t links = 0;  // unordered pairs of adjacent cells
  std::size_t moves = 0;  // directed edges of the move graph
  int diameter = 0;
};

class Topology {
 public:
  // Keeps a move from one present cell to the next (e.g. a lot without the moves
  // through its bays); empty keeps every move the map allows.
  using MoveFilter = std::function<bool(Position from, Position to)>;
  // `present[id]` says whether the slot currently holds a working cell; empty means
  // "exactly the map's cells".
  explicit Topology(const GridMap& map, const std::vector<bool>& present = {}, const MoveFilter& keep = {});

  const MoveGraph& graph() const { return graph_; }
  std::size_t vertex_count() const { return cells_.size(); }
  std::size_t move_count() const { return boost::num_edges(graph_); }
  // Unordered pairs of adjacent present cells: the communication links.
  std::size_t link_count() const { return links_; }

  // Vertex index of a cell, or -1 when the slot is not present.
  std::int64_t vertex_of(CellId id) const { return vertex_of_[id.value]; }
  CellId cell_of(std::size_t vertex) const { return cells_[vertex]; }

  // Hop distances from `source` to every slot (indexed by CellId); -1 when
  // unreachable or not present.
  std::vector<std::int32_t> distances_from(CellId source) const;
  // Hop distances from every slot to `target`, the same way.
  std::vector<std::int32_t> distances_to(CellId target) const;
  // The cells one move leaves `id` for, and those one move comes into it from, in
  // CellId order (empty when `id` is not present).
  std::vector<CellId> moves_out_of(CellId id) const;
  std::vector<CellId> moves_into(CellId id) const;
  // The same from vertex `source`, by vertex, into `hop` (-1 unreached), with
  // `queue` as scratch; both of vertex_count() entries, reused from call to call by
  // callers that run many (monitors/routing_checker.cpp). Returns the largest.
  std::int32_t hops_from_vertex(std::uint32_t source, std::vector<std::int32_t>& hop,
                                std::vector<std::uint32_t>& queue) const;
  // Hop distances from every vertex to vertex `target` (BFS over the reversed
  // moves), the same way.
  std::int32_t hops_to_vertex(std::uint32_t target, std::vector<std::int32_t>& hop,
                              std::vector<std::uint32_t>& queue) const;
  // The longest shortest route from any cell to one of `targets` (those present):
  // the diameter as seen by tables restricted to these destinations, one BFS each.
  int longest_route_to(const std::vector<CellId>& targets) const;

  // A shortest path of moves from `from` to `to`, both ends included, or empty when
  // there is none. Deterministic: BFS in vertex and edge order.
  std::vector<CellId> shortest_path(CellId from, CellId to) const;

  // Largest finite shortest-path length between any two cells (0 for <= 1 cell):
  // exact, a BFS from every cell, so cells x moves steps. `progress(done, total)`,
  // if given, hears of the sources done now and then, and at the end.
  using Progress = std::function<void(std::size_t done, std::size_t total)>;
  int diameter(const Progress& progress = {}) const;

  MapStats stats(const Progress& progress = {}) const {
    return {vertex_count(), link_count(), move_count(), diameter(progress)};
  }

 private:
  MoveGraph graph_;
  // The same out-edges as graph_, as one array (vertex v's in out_[out_begin_[v]],
  // up to out_begin_[v + 1]), for the BFS of distances and the diameter.
  std::vector<std::uint32_t> out_begin_;
  std::vector<std::uint32_t> out_;
  std::vector<std::uint32_t> in_begin_;  // the same edges reversed
  std::vector<std::uint32_t> in_;
  static std::int32_t bfs(const std::vector<std::uint32_t>& begin, const std::vector<std::uint32_t>& edges,
                          std::uint32_t source, std::vector<std::int32_t>& hop, std::vector<std::uint32_t>& queue);
  // The cells of the edges of `id` in (begin, edges), in vertex order.
  std::vector<CellId> adjacent(const std::vector<std::uint32_t>& begin, const std::vector<std::uint32_t>& edges,
                               CellId id) const;
  std::vector<CellId> cells_;
  std::vector<std::int64_t> vertex_of_;
  std::size_t links_ = 0;
};

}  // namespace afada
