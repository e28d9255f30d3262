#include "monitors/deadlock_monitor.hpp"

#include <algorithm>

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

void DeadlockMonitor::want(VehicleId v, std::optional<Position> cell) {
  VehicleState& s = vehicles_[v];
  if (s.wanted == cell) return;
  if (s.wanted) {
    auto it = wanted_by_.find(*s.wanted);
    if (--it->second == 0) wanted_by_.erase(it);
  }
  if (cell) ++wanted_by_[*cell];
  s.wanted = cell;
  graph_changed_ = true;
}

// Changes at one instant are judged together: when a change comes at a later
// instant, the graph as the earlier instant left it is judged first, at that time.
void DeadlockMonitor::settle_before_change() {
  const SimTime now = clock_.now();
  if (unjudged_since_ && *unjudged_since_ < now && graph_changed_) {
    judge(cycles(), *unjudged_since_);
    graph_changed_ = false;
  }
  unjudged_since_ = now;
}

void DeadlockMonitor::set_wanted(VehicleId v, std::optional<Position> cell) {
  settle_before_change();
  want(v, cell);
}

void DeadlockMonitor::set_work_left(VehicleId v, bool work_left) {
  account_stalls();
  VehicleState& s = vehicles_[v];
  if (work_left && !s.work_left) {  // new work: the idle clock starts now
    s.last_move = clock_.now();
    s.stalled_now = false;
  }
  s.work_left = work_left;
}

void DeadlockMonitor::on_enter(VehicleId v, Position at) {
  settle_before_change();
  VehicleState& s = vehicles_[v];  // keeps what the vehicle side said before
  s.present = true;
  if (s.wanted) graph_changed_ = true;
  s.last_move = clock_.now();
  s.stalled_now = false;
  hold(v, at);
}

void DeadlockMonitor::on_depart(VehicleId v, Position /*from*/, Position to) {
  settle_before_change();
  account_stalls();
  VehicleState& s = vehicles_[v];
  s.last_move = clock_.now();
  s.stalled_now = false;
  if (s.wanted == to) want(v, std::nullopt);  // it got the cell it waited for
  hold(v, to);
}

void DeadlockMonitor::on_arrive(VehicleId v, Position from, Position /*at*/) {
  settle_before_change();
  release(v, from);
}

void DeadlockMonitor::on_leave(VehicleId v, Position at) {
  settle_before_change();
  account_stalls();
  release(v, at);
  want(v, std::nullopt);
  vehicles_.erase(v);
}

// Every waiting vehicle has at most one out-edge (the first holder of the cell it
// wants), so the cycles are found by walking each chain once.
DeadlockMonitor::Cycles DeadlockMonitor::cycles() const {
  // The wait-for graph has out-degree at most one: dense arrays by vehicle id
  // (judged once per instant with changes, so this is the monitor's hot loop).
  constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  const std::uint32_t n = vehicles_.empty() ? 0 : vehicles_.rbegin()->first.value + 1;
  std::vector<std::uint32_t> edge(n, kNone);
  std::vector<std::uint32_t> starts;
  for (const auto& [v, s] : vehicles_) {
    if (!s.present || !s.wanted) continue;
    const auto h = holders_.find(*s.wanted);
    if (h == holders_.end()) continue;
    const auto other = std::find_if(h->second.begin(), h->second.end(), [v = v](VehicleId w) { return w != v; });
    if (other == h->second.end()) continue;
    edge[v.value] = other->value;
    starts.push_back(v.value);
  }
  Cycles found;
  std::vector<std::uint8_t> state(n, 0);  // 1 = on the current walk, 2 = done
  std::vector<std::uint32_t> walk;
  for (const std::uint32_t start : starts) {
    walk.clear();
    std::uint32_t v = start;
    bool closed = false;  // the walk came back to a vehicle on it
    while (true) {
      if (state[v] == 1) {
        closed = true;
        break;
      }
      if (state[v] == 2) break;  // joins a walk already done
      state[v] = 1;
      walk.push_back(v);
      if (edge[v] == kNone) break;  // ends at a vehicle that waits for nobody
      v = edge[v];
    }
    if (closed) {  // the cycle: from v to the walk's end
      std::vector<VehicleId> cycle;
      for (auto it = std::find(walk.begin(), walk.end(), v); it != walk.end(); ++it) cycle.push_back(VehicleId{*it});
      std::sort(cycle.begin(), cycle.end());
      found.insert(cycle);
    }
    for (const std::uint32_t w : walk) state[w] = 2;
  }
  return found;
}

void DeadlockMonitor::judge(const Cycles& now_standing, SimTime at) {
  for (auto it = standing_.begin(); it != standing_.end();) {
    if (now_standing.count(it->first) != 0) {
      ++it;
      continue;
    }
    if (to_seconds(at - it->second) >= params_.min_duration_s) {
      ended_.push_back({it->first, to_seconds(it->second), to_seconds(at)});
    }
    it = standing_.erase(it);
  }
  for (const auto& c : now_standing) standing_.emplace(c, at);
}

// Stalls are judged whenever something happens and when results are asked for.
void DeadlockMonitor::account_stalls() {
  const SimTime now = clock_.now();
  for (auto& [v, s] : vehicles_) {
    if (!s.present || !s.work_left) continue;
    const double idle = to_seconds(now - s.last_move);
    if (idle < params_.stall_s) continue;
    if (!s.stalled_now) ++stall_episodes_[v];
    s.stalled_now = true;
    longest_stall_s_ = std::max(longest_stall_s_, idle);
  }
}

std::vector<DeadlockRecord> DeadlockMonitor::deadlocks() const {
  // The standing cycles as of now, with the current instant's changes included.
  std::map<std::vector<VehicleId>, SimTime> standing = standing_;
  std::vector<DeadlockRecord> out = ended_;
  if (unjudged_since_) {
    const Cycles now_cycles = cycles();
    for (auto it = standing.begin(); it != standing.end();) {
      if (now_cycles.count(it->first) != 0) {
        ++it;
        continue;
      }
      if (to_seconds(*unjudged_since_ - it->second) >= params_.min_duration_s) {
        out.push_back({it->first, to_seconds(it->second), to_seconds(*unjudged_since_)});
      }
      it = standing.erase(it);
    }
    for (const auto& c : now_cycles) standing.emplace(c, *unjudged_since_);
  }
  for (const auto& [c, since] : standing) {
    if (to_seconds(clock_.now() - since) >= params_.min_duration_s) out.push_back({c, to_seconds(since), std::nullopt});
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
  // What account_stalls() would record now, without recording it.
  std::map<VehicleId, std::size_t> episodes = stall_episodes_;
  double longest = longest_stall_s_;
  for (const auto& [v, st] : vehicles_) {
    if (!st.present || !st.work_left) continue;
    const double idle = to_seconds(clock_.now() - st.last_move);
    if (idle < params_.stall_s) continue;
    if (!st.stalled_now) ++episodes[v];
    longest = std::max(longest, idle);
  }
  StallSummary out;
  out.vehicles = episodes.size();
  for (const auto& [v, n] : episodes) out.episodes += n;
  out.longest_s = longest;
  return out;
}

}  // namespace afada
