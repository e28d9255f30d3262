#include "monitors/deadlock_monitor.hpp"

#include <algorithm>
#include <set>

namespace afada {

DeadlockMonitor::DeadlockMonitor(const EventQueue& clock, const SafetyMonitor& occupancy, const DeadlockParams& params)
    : clock_(clock), occupancy_(occupancy), params_(params) {}

void DeadlockMonitor::set_wanted(VehicleId v, std::optional<Position> cell) {
  vehicles_[v].wanted = cell;
  update();
}

void DeadlockMonitor::set_work_left(VehicleId v, bool work_left) {
  account_stalls();
  vehicles_[v].work_left = work_left;
}

void DeadlockMonitor::on_enter(VehicleId v, Position /*at*/) {
  VehicleState& s = vehicles_[v];
  s = VehicleState{};
  s.present = true;
  s.last_move = clock_.now();
  update();
}

void DeadlockMonitor::on_depart(VehicleId v, Position /*from*/, Position /*to*/) {
  account_stalls();
  VehicleState& s = vehicles_[v];
  s.last_move = clock_.now();
  s.stalled_now = false;
  s.wanted.reset();  // it got what it waited for
  update();
}

void DeadlockMonitor::on_arrive(VehicleId /*v*/, Position /*from*/, Position /*at*/) { update(); }

void DeadlockMonitor::on_leave(VehicleId v, Position /*at*/) {
  account_stalls();
  vehicles_.erase(v);
  update();
}

// Stalls are judged whenever something happens and when results are asked for.
void DeadlockMonitor::account_stalls() {
  const SimTime now = clock_.now();
  for (auto& [v, s] : vehicles_) {
    if (!s.present || !s.work_left) continue;
    const double idle = to_seconds(now - s.last_move);
    if (idle >= params_.stall_s) {
      if (!s.stalled_now) ++stall_episodes_[v];
      s.stalled_now = true;
      longest_stall_s_ = std::max(longest_stall_s_, idle);
    }
  }
}

// Every waiting vehicle has at most one out-edge (the holder of the cell it wants),
// so the cycles are found by walking each chain once.
void DeadlockMonitor::update() {
  std::map<VehicleId, VehicleId> edge;
  for (const auto& [v, s] : vehicles_) {
    if (!s.present || !s.wanted) continue;
    const auto h = occupancy_.holder(*s.wanted);
    if (h && *h != v) edge[v] = *h;
  }
  std::set<std::vector<VehicleId>> cycles;
  std::map<VehicleId, int> state;  // 1 = on the current walk, 2 = done
  for (const auto& [start, unused] : edge) {
    std::vector<VehicleId> walk;
    VehicleId v = start;
    bool closed = false;  // the walk came back to a vehicle on it
    while (true) {
      if (state[v] == 1) {
        closed = true;
        break;
      }
      if (state[v] == 2) break;  // joins a walk already done
      state[v] = 1;
      walk.push_back(v);
      const auto it = edge.find(v);
      if (it == edge.end()) break;  // ends at a vehicle that waits for nobody
      v = it->second;
    }
    if (closed) {  // the cycle: from v to the walk's end
      std::vector<VehicleId> cycle(std::find(walk.begin(), walk.end(), v), walk.end());
      std::sort(cycle.begin(), cycle.end());
      cycles.insert(cycle);
    }
    for (VehicleId w : walk) state[w] = 2;
  }
  const SimTime now = clock_.now();
  for (auto it = standing_.begin(); it != standing_.end();) {
    if (cycles.count(it->first) != 0) {
      ++it;
      continue;
    }
    const double lasted = to_seconds(now - it->second);
    if (lasted >= params_.min_duration_s) ended_.push_back({it->first, to_seconds(it->second), to_seconds(now)});
    it = standing_.erase(it);
  }
  for (const auto& c : cycles) standing_.emplace(c, now);
}

std::vector<DeadlockRecord> DeadlockMonitor::deadlocks() const {
  std::vector<DeadlockRecord> out = ended_;
  for (const auto& [c, since] : standing_) {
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
