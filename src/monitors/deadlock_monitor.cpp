#include "monitors/deadlock_monitor.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>

namespace afada {

DeadlockMonitor::DeadlockMonitor(const EventQueue& clock, const DeadlockParams& params)
    : clock_(clock), params_(params) {}

void DeadlockMonitor::hold(VehicleId v, Position p) {
  holders_[p].insert(v);
  if (wanted_by_.count(p) != 0) graph_changed_ = true;
}

void DeadlockMonitor::release(VehicleId v, Position p) {
  auto it = holders_.find(p);
  if (it == holders_.end()) return;
  it->second.erase(v);
  if (it->second.empty()) holders_.erase(it);
  if (wanted_by_.count(p) != 0) graph_changed_ = true;
}

void DeadlockMonitor::update_waiting(VehicleId v, const VehicleState& s) {
  if (s.present && !s.wants.empty()) {
    waiting_.insert(v);
  } else {
    waiting_.erase(v);
  }
}

void DeadlockMonitor::want(VehicleId v, Position cell) {
  VehicleState& s = vehicles_[v];
  if (std::find(s.wants.begin(), s.wants.end(), cell) != s.wants.end()) return;
  s.wants.push_back(cell);
  ++wanted_by_[cell];
  update_waiting(v, s);
  graph_changed_ = true;
}

void DeadlockMonitor::want_nothing(VehicleId v) {
  VehicleState& s = vehicles_[v];
  if (s.wants.empty()) return;
  for (const Position& cell : s.wants) {
    auto it = wanted_by_.find(cell);
    if (--it->second == 0) wanted_by_.erase(it);
  }
  s.wants.clear();
  update_waiting(v, s);
  graph_changed_ = true;
}

// Changes at one instant are judged together: when a change comes at a later
// instant, the graph as the earlier instant left it is judged first, at that time.
void DeadlockMonitor::settle_before_change() {
  const SimTime now = clock_.now();
  if (unjudged_since_ && *unjudged_since_ < now && graph_changed_) {
    judge(knots(), *unjudged_since_, standing_, ended_);
    graph_changed_ = false;
  }
  unjudged_since_ = now;
}

void DeadlockMonitor::set_wanted(VehicleId v, std::optional<Position> cell) {
  settle_before_change();
  if (cell) {
    want(v, *cell);
  } else {
    want_nothing(v);
  }
}

void DeadlockMonitor::set_work_left(VehicleId v, bool work_left) {
  VehicleState& s = vehicles_[v];
  if (work_left == s.work_left) return;
  if (work_left) {
    s.last_move = clock_.now();  // new work: the idle clock starts now
  } else {
    end_idle(v, s);
  }
  s.work_left = work_left;
}

void DeadlockMonitor::on_enter(VehicleId v, Position at) {
  settle_before_change();
  VehicleState& s = vehicles_[v];  // keeps what the vehicle side said before
  s.present = true;
  if (!s.wants.empty()) graph_changed_ = true;
  update_waiting(v, s);
  s.last_move = clock_.now();
  hold(v, at);
}

void DeadlockMonitor::on_depart(VehicleId v, Position /*from*/, Position to) {
  settle_before_change();
  VehicleState& s = vehicles_[v];
  end_idle(v, s);
  s.last_move = clock_.now();
  want_nothing(v);  // it moves: what it waited for is over
  hold(v, to);
}

void DeadlockMonitor::on_arrive(VehicleId v, Position from, Position /*at*/) {
  settle_before_change();
  release(v, from);
}

void DeadlockMonitor::on_leave(VehicleId v, Position at) {
  settle_before_change();
  end_idle(v, vehicles_[v]);
  release(v, at);
  want_nothing(v);
  waiting_.erase(v);
  vehicles_.erase(v);
}

// The knots of the wait-for graph. Only waiting vehicles have edges, so the work is
// in the number of them (and their wants), not in the number of vehicles.
//  1. A waiting vehicle is blocked when every cell it wants is held by another.
//  2. The vehicles caught for good are the largest set of blocked vehicles whose
//     edges all stay inside it: peel off every vehicle with an edge to one that is
//     not blocked, until none is left to peel.
//  3. The knots are the strongly connected components of what remains that no edge
//     leaves; the rest of it waits (directly or not) for a knot.
DeadlockMonitor::Knots DeadlockMonitor::knots() const {
  const std::vector<VehicleId> ids(waiting_.begin(), waiting_.end());  // in id order
  const std::size_t n = ids.size();
  const auto index_of = [&ids](VehicleId v) -> std::optional<std::size_t> {
    const auto it = std::lower_bound(ids.begin(), ids.end(), v);
    if (it == ids.end() || *it != v) return std::nullopt;
    return static_cast<std::size_t>(it - ids.begin());
  };
  std::vector<std::vector<std::size_t>> out(n);
  std::vector<std::vector<std::size_t>> in(n);
  std::vector<bool> caught(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    for (const Position& cell : vehicles_.at(ids[i]).wants) {
      const auto h = holders_.find(cell);
      bool held = false;
      if (h != holders_.end()) {
        for (VehicleId w : h->second) {
          if (w == ids[i]) continue;
          held = true;
          const auto j = index_of(w);
          if (!j) {
            caught[i] = false;  // waits for a vehicle that is not waiting
            continue;
          }
          out[i].push_back(*j);
          in[*j].push_back(i);
        }
      }
      if (!held) caught[i] = false;  // a wanted cell is free
    }
  }
  std::vector<std::size_t> peel;
  for (std::size_t i = 0; i < n; ++i) {
    if (!caught[i]) peel.push_back(i);
  }
  while (!peel.empty()) {
    const std::size_t j = peel.back();
    peel.pop_back();
    for (const std::size_t i : in[j]) {
      if (caught[i]) {
        caught[i] = false;
        peel.push_back(i);
      }
    }
  }
  Knots found;
  std::vector<std::size_t> members;  // of the caught subgraph, by index into ids
  for (std::size_t i = 0; i < n; ++i) {
    if (caught[i]) members.push_back(i);
  }
  if (members.empty()) return found;
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
  Graph g(members.size());
  std::vector<std::size_t> local(n, 0);
  for (std::size_t k = 0; k < members.size(); ++k) local[members[k]] = k;
  for (std::size_t k = 0; k < members.size(); ++k) {
    for (const std::size_t j : out[members[k]]) boost::add_edge(k, local[j], g);  // caught: j is caught too
  }
  std::vector<int> component(members.size());
  const int count = boost::strong_components(
      g, boost::make_iterator_property_map(component.begin(), boost::get(boost::vertex_index, g)));
  std::vector<bool> left(static_cast<std::size_t>(count), false);  // an edge leaves the component
  for (std::size_t k = 0; k < members.size(); ++k) {
    for (const std::size_t j : out[members[k]]) {
      if (component[local[j]] != component[k]) left[static_cast<std::size_t>(component[k])] = true;
    }
  }
  std::vector<std::vector<std::size_t>> by_component(static_cast<std::size_t>(count));  // knots' members
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto c = static_cast<std::size_t>(component[k]);
    if (!left[c]) by_component[c].push_back(members[k]);
  }
  // Who is caught in each knot: it, and every caught vehicle that waits for it.
  std::vector<std::size_t> mark(n, n);  // the knot (by component) that last reached it
  for (std::size_t c = 0; c < by_component.size(); ++c) {
    if (by_component[c].empty()) continue;
    std::vector<std::size_t> stack = by_component[c];
    for (const std::size_t i : stack) mark[i] = c;
    std::size_t reached = 0;
    while (!stack.empty()) {
      const std::size_t j = stack.back();
      stack.pop_back();
      ++reached;
      for (const std::size_t i : in[j]) {
        if (caught[i] && mark[i] != c) {
          mark[i] = c;
          stack.push_back(i);
        }
      }
    }
    std::vector<VehicleId> knot;
    for (const std::size_t i : by_component[c]) knot.push_back(ids[i]);  // in id order, as ids
    found.emplace(std::move(knot), reached);
  }
  return found;
}

void DeadlockMonitor::judge(const Knots& now_standing, SimTime at, Standing& standing,
                            std::vector<DeadlockRecord>& ended) const {
  for (auto it = standing.begin(); it != standing.end();) {
    const auto now = now_standing.find(it->first);
    if (now != now_standing.end()) {
      it->second.caught = std::max(it->second.caught, now->second);
      ++it;
      continue;
    }
    if (to_seconds(at - it->second.since) >= params_.min_duration_s) {
      ended.push_back({it->first, to_seconds(it->second.since), to_seconds(at), it->second.caught});
    }
    it = standing.erase(it);
  }
  for (const auto& [knot, caught] : now_standing) standing.emplace(knot, Since{at, caught});
}

void DeadlockMonitor::end_idle(VehicleId v, const VehicleState& s) {
  if (!s.present || !s.work_left) return;
  const double idle = to_seconds(clock_.now() - s.last_move);
  if (idle < params_.stall_s) return;
  ++stall_episodes_[v];
  longest_stall_s_ = std::max(longest_stall_s_, idle);
}

std::vector<DeadlockRecord> DeadlockMonitor::deadlocks() const {
  // The standing knots as of now, with the current instant's changes included.
  Standing standing = standing_;
  std::vector<DeadlockRecord> out = ended_;
  if (unjudged_since_) judge(knots(), *unjudged_since_, standing, out);
  for (const auto& [knot, s] : standing) {
    if (to_seconds(clock_.now() - s.since) >= params_.min_duration_s) {
      out.push_back({knot, to_seconds(s.since), std::nullopt, s.caught});
    }
  }
  return out;
}

std::size_t DeadlockMonitor::open() const {
  const auto all = deadlocks();
  return static_cast<std::size_t>(
      std::count_if(all.begin(), all.end(), [](const DeadlockRecord& d) { return !d.end_s; }));
}

double DeadlockMonitor::total_s() const {
  double t = 0.0;
  const double now = to_seconds(clock_.now());
  for (const auto& d : deadlocks()) t += d.end_s.value_or(now) - d.start_s;
  return t;
}

StallSummary DeadlockMonitor::stalls() const {
  // With the idle times that have not ended yet counted as if they ended now.
  std::map<VehicleId, std::size_t> episodes = stall_episodes_;
  double longest = longest_stall_s_;
  for (const auto& [v, st] : vehicles_) {
    if (!st.present || !st.work_left) continue;
    const double idle = to_seconds(clock_.now() - st.last_move);
    if (idle < params_.stall_s) continue;
    ++episodes[v];
    longest = std::max(longest, idle);
  }
  StallSummary out;
  out.vehicles = episodes.size();
  for (const auto& [v, n] : episodes) out.episodes += n;
  out.longest_s = longest;
  return out;
}

}  // namespace afada
