#include "experiments/step_attribution.hpp"

#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <stdexcept>

#include "core/topology.hpp"

namespace afada {

namespace {

constexpr std::int32_t kUnreachable = -1;

// The floor as the failure process left it after its first `k` events, and BFS
// distances on it, computed once per state and destination.
class LiveMaps {
 public:
  LiveMaps(const GridMap& map, const std::vector<FailureEvent>& failures) : map_(map), failures_(failures) {}

  // The number of failure events at or before `t_s` (the state the live map is in).
  std::size_t state_at(double t_s) const {
    std::size_t k = 0;
    while (k < failures_.size() && failures_[k].t_s <= t_s) ++k;
    return k;
  }
  // Distances to `to` on the live map of state k, by slot (-1: unreachable or failed).
  const std::vector<std::int32_t>& to(std::size_t k, Position to) { return distances(k, to, true); }
  // Distances from `from`, the same way.
  const std::vector<std::int32_t>& from(std::size_t k, Position from) { return distances(k, from, false); }
  // The cells failed in state k, and those failed at some point up to it.
  std::vector<bool> failed(std::size_t k, bool ever) const {
    std::vector<bool> out(map_.slot_count(), false);
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t c = map_.id_of(failures_[i].cell).value;
      out[c] = ever ? (out[c] || failures_[i].failed) : failures_[i].failed;
    }
    return out;
  }

 private:
  const std::vector<std::int32_t>& distances(std::size_t k, Position p, bool reverse) {
    auto& slot = cache_[{k, map_.id_of(p).value, reverse}];
    if (!slot.empty()) return slot;
    const Topology& t = topology(k);
    slot.assign(map_.slot_count(), kUnreachable);
    const std::int64_t v = t.vertex_of(map_.id_of(p));
    if (v < 0) return slot;
    std::vector<std::int32_t> hop(t.vertex_count());
    std::vector<std::uint32_t> queue(t.vertex_count());
    if (reverse) {
      t.hops_to_vertex(static_cast<std::uint32_t>(v), hop, queue);
    } else {
      t.hops_from_vertex(static_cast<std::uint32_t>(v), hop, queue);
    }
    for (std::uint32_t u = 0; u < t.vertex_count(); ++u) slot[t.cell_of(u).value] = hop[u];
    return slot;
  }
  const Topology& topology(std::size_t k) {
    auto& t = topologies_[k];
    if (!t) {
      std::vector<bool> live(map_.slot_count(), false);
      const std::vector<bool> down = failed(k, false);
      for (std::uint32_t s = 0; s < map_.slot_count(); ++s) {
        live[s] = map_.has_cell(map_.position_of(CellId{s})) && !down[s];
      }
      t = std::make_unique<Topology>(map_, live);
    }
    return *t;
  }

  const GridMap& map_;
  const std::vector<FailureEvent>& failures_;
  std::map<std::size_t, std::unique_ptr<Topology>> topologies_;
  std::map<std::tuple<std::size_t, std::uint32_t, bool>, std::vector<std::int32_t>> cache_;
};

// The robot's way on the current trip with its loops erased: each cell with the
// time it was left towards the next one. A move back onto a cell of it retraces.
struct Way {
  std::vector<Position> cells;
  std::vector<double> left_s;
  void reset(Position at) {
    cells.assign(1, at);
    left_s.assign(1, 0.0);
  }
  struct Retraced {
    double left_s;     // when the robot had left the cell it is back on
    Position onward;   // for this cell
  };
  // Moves on to `to`, leaving the last cell at `t_s`; says when the move retraces
  // (then what followed `to` is dropped).
  std::optional<Retraced> move(Position to, double t_s) {
    for (std::size_t k = 0; k + 1 < cells.size(); ++k) {
      if (cells[k] == to) {
        const Retraced r{left_s[k], cells[k + 1]};
        cells.resize(k + 1);
        left_s.resize(k + 1);
        return r;
      }
    }
    left_s.back() = t_s;
    cells.push_back(to);
    left_s.push_back(0.0);
    return std::nullopt;
  }
};

bool adjacent(Position a, Position b) {
  for (Direction d : kDirections) {
    if (step(a, d) == b) return true;
  }
  return false;
}

}  // namespace

StepAttribution attribute_steps(const GridMap& map, Position start, const std::vector<Position>& destinations,
                                const std::vector<MoveRecord>& moves, const std::vector<FailureEvent>& failures,
                                double end_s) {
  StepAttribution out;
  LiveMaps live(map, failures);
  const auto whole = [&](Position to) -> const std::vector<std::int32_t>& { return live.to(0, to); };
  const auto dist = [&](const std::vector<std::int32_t>& d, Position p) { return d[map.id_of(p).value]; };
  {
    Position at = start;
    for (Position d : destinations) {
      const std::int32_t n = dist(whole(d), at);
      if (n < 0) throw std::invalid_argument("attribute_steps: a destination is unreachable on the whole map");
      out.optimal_steps += static_cast<std::uint64_t>(n);
      at = d;
    }
  }
  std::size_t next = 0;
  Position at = start;
  while (next < destinations.size() && destinations[next] == at) ++next;
  Way way;
  way.reset(at);
  bool standing = false;  // on a cell with a destination left, since standing_since
  double standing_since = 0.0;
  const auto wait_until = [&](double until_s) {
    if (!standing || next >= destinations.size()) return;
    const Position d = destinations[next];
    double from = standing_since;
    // The live map changes only at failure events: judge each piece between them.
    for (std::size_t k = live.state_at(from);; ++k) {
      const double to = k < failures.size() ? std::min(until_s, failures[k].t_s) : until_s;
      if (to > from) {
        out.wait_s += to - from;
        if (dist(live.to(k, d), at) < 0) out.wait_disconnected_s += to - from;
      }
      from = std::max(from, to);
      if (k >= failures.size() || failures[k].t_s >= until_s) break;
    }
  };
  for (const MoveRecord& m : moves) {
    if (!m.from || !m.to) {  // an entry (the robot stands at its start from now) or a leave
      if (m.to) {
        standing = true;
        standing_since = m.t_arrive_s;
      }
      continue;
    }
    if (*m.from != at || !adjacent(*m.from, *m.to)) {
      throw std::invalid_argument("attribute_steps: the moves do not chain from cell to adjacent cell");
    }
    wait_until(m.t_depart_s);
    standing = false;
    ++out.steps;
    if (next >= destinations.size()) {
      at = *m.to;
      continue;
    }
    const Position d = destinations[next];
    const Position a = *m.from;
    const Position b = *m.to;
    const std::optional<Way::Retraced> back = way.move(b, m.t_depart_s);
    // A move costs 1 + F(b) - F(a) steps over the optimum (F: the whole map's
    // distance to d), which telescopes to steps - optimum over a trip: 0 towards d,
    // 2 away from it on a grid without one-way cells.
    const std::int32_t fa = dist(whole(d), a);
    const std::int32_t fb = dist(whole(d), b);
    const std::uint64_t cost = fb < 0 ? 2 : static_cast<std::uint64_t>(1 + fb - fa);
    if (cost > 0) {
      const std::size_t k = live.state_at(m.t_depart_s);
      const auto& l = live.to(k, d);
      std::uint64_t* category = &out.other;
      if (dist(l, a) < 0) {
        category = &out.disconnected;
      } else if (dist(l, b) >= 0 && dist(l, b) == dist(l, a) - 1) {
        category = &out.detour;
        if (back) {
          // It had stepped on from b towards the failure; was the move already a
          // needless one then?
          const auto& lt = live.to(live.state_at(back->left_s), d);
          const bool good_then = dist(lt, b) >= 0 && dist(lt, back->onward) == dist(lt, b) - 1;
          category = good_then ? &out.new_failure : &out.approach;
        }
      } else {
        // On no live shortest way: a cell on one of them that had failed before and
        // is correct again explains it.
        const auto& from_a = live.from(k, a);
        const std::vector<bool> ever = live.failed(k, true);
        const std::vector<bool> now = live.failed(k, false);
        for (std::uint32_t s = 0; s < map.slot_count(); ++s) {
          if (from_a[s] >= 0 && l[s] >= 0 && from_a[s] + l[s] == dist(l, a) && ever[s] && !now[s]) {
            category = &out.stale;
            break;
          }
        }
      }
      *category += cost;
    }
    at = b;
    while (next < destinations.size() && destinations[next] == at) {
      ++next;
      way.reset(at);
    }
    standing = true;
    standing_since = m.t_arrive_s;
  }
  wait_until(end_s);
  return out;
}

}  // namespace afada
