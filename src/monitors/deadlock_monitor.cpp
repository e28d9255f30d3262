#include "monitors/deadlock_monitor.hpp"

#include <algorithm>

namespace afada {

DeadlockMonitor::DeadlockMonitor(const EventQueue& clock, const DeadlockParams& params)
    : clock_(clock), params_(params) {}

namespace {

void erase_one(std::vector<VehicleId>& from, VehicleId v) {
  const auto it = std::find(from.begin(), from.end(), v);
  if (it != from.end()) from.erase(it);
}

bool contains(const std::vector<VehicleId>& sorted, VehicleId v) {
  return std::binary_search(sorted.begin(), sorted.end(), v);
}

}  // namespace

// One judgment's view of the wait-for graph. Which vehicles can still get away
// (reach one that does not wait, or a wanted cell that is free) is found from the
// vehicles asked about only, and remembered for the rest of the judgment.
class DeadlockMonitor::Search {
 public:
  explicit Search(const DeadlockMonitor& m) : m_(m) {}

  // Whether v is blocked (it waits, and every cell it wants is held by another),
  // with the vehicles it waits for appended to `out`.
  bool blocked(VehicleId v, std::vector<VehicleId>& out) const {
    const VehicleState& s = m_.vehicles_[v.value];
    if (!s.present || s.wants.empty()) return false;
    for (const Position& cell : s.wants) {
      const auto h = m_.holders_.find(cell);
      bool held = false;
      if (h != m_.holders_.end()) {
        for (const VehicleId w : h->second) {
          if (w == v) continue;
          held = true;
          out.push_back(w);
        }
      }
      if (!held) return false;
    }
    return true;
  }

  // Whether v is caught: every vehicle it can reach (itself included) is blocked.
  // `reach`, if given, gets them all. A search that finds a way out marks the
  // vehicles on the path to it as free.
  bool caught(VehicleId v, std::vector<VehicleId>* reach) {
    const auto known = free_.find(v.value);
    if (known != free_.end() && (known->second || reach == nullptr)) return !known->second;
    std::vector<VehicleId> order{v};
    std::unordered_map<std::uint32_t, VehicleId> parent{{v.value, v}};
    std::vector<VehicleId> next;
    for (std::size_t i = 0; i < order.size(); ++i) {
      const VehicleId w = order[i];
      const auto memo = free_.find(w.value);
      bool way_out = memo != free_.end() && memo->second;
      if (memo != free_.end() && !memo->second && reach == nullptr && i > 0) continue;  // caught: all it reaches is
      next.clear();
      if (!way_out) way_out = !blocked(w, next);
      if (way_out) {
        for (VehicleId x = w;; x = parent.at(x.value)) {
          free_[x.value] = true;
          if (x == v) break;
        }
        return false;
      }
      for (const VehicleId u : next) {
        if (parent.emplace(u.value, w).second) order.push_back(u);
      }
    }
    for (const VehicleId w : order) free_[w.value] = false;
    if (reach != nullptr) *reach = std::move(order);
    return true;
  }

  // The knot v is in, in id order, if it is in one: v is caught, and every vehicle
  // it can reach can reach it back.
  std::optional<std::vector<VehicleId>> knot_of(VehicleId v) {
    std::vector<VehicleId> reach;
    if (!caught(v, &reach)) return std::nullopt;
    std::sort(reach.begin(), reach.end());
    std::vector<std::vector<std::size_t>> back(reach.size());  // who waits for each
    std::vector<VehicleId> out;
    for (std::size_t i = 0; i < reach.size(); ++i) {
      out.clear();
      blocked(reach[i], out);
      for (const VehicleId u : out) {
        back[static_cast<std::size_t>(std::lower_bound(reach.begin(), reach.end(), u) - reach.begin())].push_back(i);
      }
    }
    std::vector<bool> seen(reach.size(), false);
    std::vector<std::size_t> stack{
        static_cast<std::size_t>(std::lower_bound(reach.begin(), reach.end(), v) - reach.begin())};
    seen[stack.front()] = true;
    std::size_t count = 1;
    while (!stack.empty()) {
      const std::size_t j = stack.back();
      stack.pop_back();
      for (const std::size_t i : back[j]) {
        if (seen[i]) continue;
        seen[i] = true;
        ++count;
        stack.push_back(i);
      }
    }
    if (count != reach.size()) return std::nullopt;  // v waits for a knot it is not part of
    return reach;
  }

  // The vehicles caught in a knot: it, and every caught vehicle that waits for a
  // cell held by one of them (every vehicle a caught one reaches is caught too).
  std::size_t caught_in(const std::vector<VehicleId>& knot) {
    std::vector<VehicleId> stack = knot;
    std::vector<VehicleId> seen = knot;  // small: sorted on insertion
    while (!stack.empty()) {
      const VehicleId x = stack.back();
      stack.pop_back();
      for (const Position& cell : m_.vehicles_[x.value].holds) {
        const auto ws = m_.wanters_.find(cell);
        if (ws == m_.wanters_.end()) continue;
        for (const VehicleId w : ws->second) {
          const auto at = std::lower_bound(seen.begin(), seen.end(), w);
          if (at != seen.end() && *at == w) continue;
          if (!caught(w, nullptr)) continue;
          seen.insert(at, w);
          stack.push_back(w);
        }
      }
    }
    return seen.size();
  }

 private:
  const DeadlockMonitor& m_;
  std::unordered_map<std::uint32_t, bool> free_;  // by vehicle: true = has a way out, false = caught
};

DeadlockMonitor::VehicleState& DeadlockMonitor::state(VehicleId v) {
  if (v.value >= vehicles_.size()) vehicles_.resize(v.value + 1);
  return vehicles_[v.value];
}

void DeadlockMonitor::touch(VehicleId v) {
  VehicleState& s = state(v);
  if (s.touched) return;
  s.touched = true;
  touched_.push_back(v);
}

void DeadlockMonitor::hold(VehicleId v, Position p) {
  holders_[p].push_back(v);
  state(v).holds.push_back(p);
  const auto ws = wanters_.find(p);
  if (ws != wanters_.end()) {
    for (const VehicleId w : ws->second) touch(w);
  }
}

void DeadlockMonitor::release(VehicleId v, Position p) {
  auto it = holders_.find(p);
  if (it == holders_.end()) return;
  erase_one(it->second, v);  // an emptied cell keeps its entry: held again soon, without new allocations
  std::vector<Position>& holds = state(v).holds;
  const auto h = std::find(holds.begin(), holds.end(), p);
  if (h != holds.end()) holds.erase(h);
  const auto ws = wanters_.find(p);
  if (ws != wanters_.end()) {
    for (const VehicleId w : ws->second) touch(w);
  }
}

void DeadlockMonitor::want(VehicleId v, Position cell) {
  std::vector<Position>& wants = state(v).wants;
  if (std::find(wants.begin(), wants.end(), cell) != wants.end()) return;
  wants.push_back(cell);
  wanters_[cell].push_back(v);
  touch(v);
}

void DeadlockMonitor::want_nothing(VehicleId v) {
  std::vector<Position>& wants = state(v).wants;
  if (wants.empty()) return;
  for (const Position& cell : wants) {
    auto it = wanters_.find(cell);
    if (it == wanters_.end()) continue;  // cannot happen: every want is listed
    erase_one(it->second, v);
    if (it->second.empty()) wanters_.erase(it);
  }
  wants.clear();
  touch(v);
}

// Changes at one instant are judged together: when a change comes at a later
// instant, the graph as the earlier instant left it is judged first, at that time.
void DeadlockMonitor::settle_before_change() {
  const SimTime now = clock_.now();
  if (unjudged_since_ && *unjudged_since_ < now && !touched_.empty()) {
    judge(touched_, *unjudged_since_, standing_, ended_);
    for (const VehicleId v : touched_) {
      if (v.value < vehicles_.size()) vehicles_[v.value].touched = false;
    }
    touched_.clear();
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
  VehicleState& s = state(v);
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
  VehicleState& s = state(v);  // keeps what the vehicle side said before
  s.present = true;
  s.last_move = clock_.now();
  touch(v);
  hold(v, at);
}

void DeadlockMonitor::on_depart(VehicleId v, Position /*from*/, Position to) {
  settle_before_change();
  VehicleState& s = state(v);
  end_idle(v, s);
  s.last_move = clock_.now();
  want_nothing(v);  // it moves: what it waited for is over
  touch(v);
  hold(v, to);
}

void DeadlockMonitor::on_arrive(VehicleId v, Position from, Position /*at*/) {
  settle_before_change();
  release(v, from);
}

void DeadlockMonitor::on_leave(VehicleId v, Position /*at*/) {
  settle_before_change();
  end_idle(v, state(v));
  const std::vector<Position> holds = state(v).holds;
  for (const Position& p : holds) release(v, p);
  want_nothing(v);
  touch(v);
  const bool touched = state(v).touched;
  state(v) = VehicleState{};  // gone: a vehicle that enters again starts afresh
  state(v).touched = touched;
}

// A knot stands until one of its own vehicles is touched (no edge leaves a knot, so
// nothing outside it can undo it), and a new knot contains a touched vehicle (a set
// of untouched ones that is a knot now was one before). So only the touched
// vehicles are searched for the knot they are in.
void DeadlockMonitor::judge(const std::vector<VehicleId>& touched, SimTime at, Standing& standing,
                            std::vector<DeadlockRecord>& ended) const {
  std::vector<VehicleId> candidates = touched;
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  Standing next;
  for (const auto& [knot, since] : standing) {
    if (std::none_of(knot.begin(), knot.end(), [&](VehicleId v) { return contains(candidates, v); })) {
      next.emplace(knot, since);
    }
  }
  Search search(*this);
  std::vector<VehicleId> placed;  // in a knot found at this judgment
  for (const VehicleId v : candidates) {
    if (contains(placed, v)) continue;
    auto knot = search.knot_of(v);
    if (!knot) continue;
    placed.insert(placed.end(), knot->begin(), knot->end());
    std::sort(placed.begin(), placed.end());
    const auto before = standing.find(*knot);
    const Since since = before != standing.end() ? before->second : Since{at, search.caught_in(*knot)};
    next.emplace(std::move(*knot), since);
  }
  for (const auto& [knot, since] : standing) {
    if (next.count(knot) == 0 && to_seconds(at - since.since) >= params_.min_duration_s) {
      ended.push_back({knot, to_seconds(since.since), to_seconds(at), since.caught});
    }
  }
  standing = std::move(next);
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
  if (unjudged_since_ && !touched_.empty()) judge(touched_, *unjudged_since_, standing, out);
  Search search(*this);
  for (const auto& [knot, s] : standing) {
    if (to_seconds(clock_.now() - s.since) >= params_.min_duration_s) {
      out.push_back({knot, to_seconds(s.since), std::nullopt, std::max(s.caught, search.caught_in(knot))});
    }
  }
  return out;
}

DeadlockSummary DeadlockMonitor::summary() const {
  DeadlockSummary out;
  out.knots = deadlocks();
  const double now = to_seconds(clock_.now());
  for (const DeadlockRecord& d : out.knots) {
    if (!d.end_s) ++out.open;
    out.total_s += d.end_s.value_or(now) - d.start_s;
  }
  return out;
}

StallSummary DeadlockMonitor::stalls() const {
  // With the idle times that have not ended yet counted as if they ended now.
  std::map<VehicleId, std::size_t> episodes = stall_episodes_;
  double longest = longest_stall_s_;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const VehicleState& st = vehicles_[i];
    const VehicleId v{static_cast<std::uint32_t>(i)};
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
