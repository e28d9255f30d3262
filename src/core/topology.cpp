#include "core/topology.hpp"

#include <algorithm>
#include <boost/graph/breadth_first_search.hpp>
#include <boost/graph/visitors.hpp>

namespace afada {

Topology::Topology(const GridMap& map, const std::vector<bool>& present, const MoveFilter& keep)
    : vertex_of_(map.slot_count(), -1) {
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
      if (GridMap::move_allowed(map.spec_for_added_cell(p), map.spec_for_added_cell(q), d) && (!keep || keep(p, q))) {
        boost::add_edge(static_cast<std::size_t>(vertex_of(id)), static_cast<std::size_t>(vertex_of(map.id_of(q))),
                        graph_);
      }
    }
  }
  out_begin_.reserve(cells_.size() + 1);
  out_.reserve(boost::num_edges(graph_));
  for (std::size_t v = 0; v < cells_.size(); ++v) {
    out_begin_.push_back(static_cast<std::uint32_t>(out_.size()));
    for (auto [e, end] = boost::out_edges(v, graph_); e != end; ++e) {
      out_.push_back(static_cast<std::uint32_t>(boost::target(*e, graph_)));
    }
  }
  out_begin_.push_back(static_cast<std::uint32_t>(out_.size()));
  // The same edges reversed, for distances to a vertex (in_ of v: the vertices with an edge to v).
  in_begin_.assign(cells_.size() + 1, 0);
  for (const std::uint32_t w : out_) ++in_begin_[w + 1];
  for (std::size_t v = 0; v < cells_.size(); ++v) in_begin_[v + 1] += in_begin_[v];
  in_.resize(out_.size());
  std::vector<std::uint32_t> fill(in_begin_.begin(), in_begin_.end() - 1);
  for (std::uint32_t v = 0; v < cells_.size(); ++v) {
    for (std::uint32_t i = out_begin_[v]; i < out_begin_[v + 1]; ++i) in_[fill[out_[i]]++] = v;
  }
}

std::int32_t Topology::hops_from_vertex(std::uint32_t source, std::vector<std::int32_t>& hop,
                                        std::vector<std::uint32_t>& queue) const {
  return bfs(out_begin_, out_, source, hop, queue);
}

std::int32_t Topology::hops_to_vertex(std::uint32_t target, std::vector<std::int32_t>& hop,
                                      std::vector<std::uint32_t>& queue) const {
  return bfs(in_begin_, in_, target, hop, queue);
}

int Topology::longest_route_to(const std::vector<CellId>& targets) const {
  std::vector<std::int32_t> hop(cells_.size());
  std::vector<std::uint32_t> queue(cells_.size());
  std::int32_t best = 0;
  for (const CellId t : targets) {
    const std::int64_t v = vertex_of(t);
    if (v >= 0) best = std::max(best, hops_to_vertex(static_cast<std::uint32_t>(v), hop, queue));
  }
  return best;
}

std::int32_t Topology::bfs(const std::vector<std::uint32_t>& begin, const std::vector<std::uint32_t>& edges,
                           std::uint32_t source, std::vector<std::int32_t>& hop, std::vector<std::uint32_t>& queue) {
  std::fill(hop.begin(), hop.end(), -1);
  hop[source] = 0;
  queue[0] = source;
  std::size_t head = 0, tail = 1;
  while (head < tail) {
    const std::uint32_t u = queue[head++];
    const std::int32_t next = hop[u] + 1;
    for (std::uint32_t i = begin[u]; i < begin[u + 1]; ++i) {
      const std::uint32_t w = edges[i];
      if (hop[w] < 0) {
        hop[w] = next;
        queue[tail++] = w;
      }
    }
  }
  return hop[queue[tail - 1]];  // BFS order: the last reached is the farthest
}

namespace {

// Hops by slot from hops by vertex (-1 for the slots without a cell).
std::vector<std::int32_t> by_slot(const std::vector<CellId>& cells, std::size_t slots,
                                  const std::vector<std::int32_t>& hop) {
  std::vector<std::int32_t> out(slots, -1);
  for (std::size_t v = 0; v < cells.size(); ++v) out[cells[v].value] = hop[v];
  return out;
}

}  // namespace

std::vector<std::int32_t> Topology::distances_from(CellId source) const {
  const std::int64_t s = vertex_of(source);
  if (s < 0) return std::vector<std::int32_t>(vertex_of_.size(), -1);
  std::vector<std::int32_t> hop(cells_.size());
  std::vector<std::uint32_t> queue(cells_.size());
  hops_from_vertex(static_cast<std::uint32_t>(s), hop, queue);
  return by_slot(cells_, vertex_of_.size(), hop);
}

std::vector<std::int32_t> Topology::distances_to(CellId target) const {
  const std::int64_t t = vertex_of(target);
  if (t < 0) return std::vector<std::int32_t>(vertex_of_.size(), -1);
  std::vector<std::int32_t> hop(cells_.size());
  std::vector<std::uint32_t> queue(cells_.size());
  hops_to_vertex(static_cast<std::uint32_t>(t), hop, queue);
  return by_slot(cells_, vertex_of_.size(), hop);
}

std::vector<CellId> Topology::adjacent(const std::vector<std::uint32_t>& begin, const std::vector<std::uint32_t>& edges,
                                      CellId id) const {
  std::vector<CellId> out;
  const std::int64_t v = vertex_of(id);
  if (v < 0) return out;
  const auto u = static_cast<std::size_t>(v);
  for (std::uint32_t i = begin[u]; i < begin[u + 1]; ++i) out.push_back(cells_[edges[i]]);
  return out;
}

std::vector<CellId> Topology::moves_out_of(CellId id) const { return adjacent(out_begin_, out_, id); }

std::vector<CellId> Topology::moves_into(CellId id) const { return adjacent(in_begin_, in_, id); }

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

int Topology::diameter(const Progress& progress) const {
  std::vector<std::int32_t> hop(cells_.size());
  std::vector<std::uint32_t> queue(cells_.size());
  std::int32_t best = 0;
  const std::size_t n = cells_.size();
  // About every 2^26 steps of BFS (a fraction of a second), and at the end.
  const std::size_t every = std::max<std::size_t>(1, (std::size_t{1} << 26U) / (n + out_.size() + 1));
  for (std::size_t v = 0; v < n; ++v) {
    best = std::max(best, hops_from_vertex(static_cast<std::uint32_t>(v), hop, queue));
    if (progress && ((v + 1) % every == 0 || v + 1 == n)) progress(v + 1, n);
  }
  return best;
}

}  // namespace afada
