#include "core/topology.hpp"

#include <algorithm>
#include <boost/graph/breadth_first_search.hpp>
#include <boost/graph/visitors.hpp>

namespace afada {

Topology::Topology(const GridMap& map, const std::vector<bool>& present) : vertex_of_(map.slot_count(), -1) {
  auto is_present = [&](Position p) {
    if (!map.inside(p)) return false;
    return present.empty() ? map.has_cell(p) : static_cast<bool>(present[map.id_of(p).value]);
  };
  for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
    if (is_present(map.position_of(CellId{v}))) {
      vertex_of_[v] = static_cast<std::int64_t>(cells_.size());
      cells_.push_back(CellId{v});
    }
  }
  for (std::size_t i = 0; i < cells_.size(); ++i) boost::add_vertex(graph_);
  for (CellId id : cells_) {
    const Position p = map.position_of(id);
    for (Direction d : kDirections) {
      const Position q = step(p, d);
      if (!is_present(q)) continue;
      if (d == Direction::East || d == Direction::South) ++links_;
      // A cell added where the map has none moves like an open cell.
      if (GridMap::move_allowed(map.spec_for_added_cell(p), map.spec_for_added_cell(q), d)) {
        boost::add_edge(static_cast<std::size_t>(vertex_of(id)), static_cast<std::size_t>(vertex_of(map.id_of(q))),
                        graph_);
      }
    }
  }
}

std::vector<std::int32_t> Topology::distances_from(CellId source) const {
  std::vector<std::int32_t> by_slot(vertex_of_.size(), -1);
  const std::int64_t s = vertex_of(source);
  if (s < 0) return by_slot;
  std::vector<std::int32_t> hop(cells_.size(), 0);
  boost::breadth_first_search(
      graph_, static_cast<std::size_t>(s),
      boost::visitor(boost::make_bfs_visitor(boost::record_distances(
          boost::make_iterator_property_map(hop.begin(), boost::get(boost::vertex_index, graph_)),
          boost::on_tree_edge()))));
  for (std::size_t v = 0; v < cells_.size(); ++v) {
    if (v == static_cast<std::size_t>(s) || hop[v] > 0) by_slot[cells_[v].value] = hop[v];
  }
  return by_slot;
}

std::vector<CellId> Topology::shortest_path(CellId from, CellId to) const {
  const std::int64_t s = vertex_of(from);
  const std::int64_t t = vertex_of(to);
  if (s < 0 || t < 0) return {};
  std::vector<std::size_t> pred(cells_.size());
  for (std::size_t v = 0; v < pred.size(); ++v) pred[v] = v;
  boost::breadth_first_search(
      graph_, static_cast<std::size_t>(s),
      boost::visitor(boost::make_bfs_visitor(boost::record_predecessors(
          boost::make_iterator_property_map(pred.begin(), boost::get(boost::vertex_index, graph_)),
          boost::on_tree_edge()))));
  if (s != t && pred[static_cast<std::size_t>(t)] == static_cast<std::size_t>(t)) return {};
  std::vector<CellId> path;
  for (auto v = static_cast<std::size_t>(t);; v = pred[v]) {
    path.push_back(cells_[v]);
    if (v == static_cast<std::size_t>(s)) break;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

int Topology::diameter() const {
  int best = 0;
  for (CellId c : cells_) {
    const auto d = distances_from(c);
    best = std::max(best, *std::max_element(d.begin(), d.end()));
  }
  return best;
}

}  // namespace afada
