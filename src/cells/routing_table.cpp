#include "cells/routing_table.hpp"

#include <algorithm>
#include <stdexcept>

namespace afada {

RoutingTable::RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter,
                           TableWorkspace& workspace)
    : self_(self), key_count_(key_count), max_diameter_(max_diameter), ws_(&workspace) {
  if (self.value >= key_count) throw std::invalid_argument("RoutingTable: self id outside the key space");
  if (max_diameter == 0 || max_diameter > kMaxDiameterLimit) {
    throw std::invalid_argument("RoutingTable: max diameter must be in 1..65534");
  }
  if (ws_->slot_of_.size() < key_count) ws_->slot_of_.resize(key_count, 0);
  reset_empty();
}

void RoutingTable::reset_empty() {
  auto s = std::make_shared<DistSnapshot>();
  s->version = ws_->take_version();
  s->dist.assign(key_count_, kNoRoute);
  current_ = std::move(s);
  next_.assign(key_count_, kNextNone);
  used_ = {};
  need_full_ = true;
}

void RoutingTable::corrupt(Rng& rng) {
  auto s = std::make_shared<DistSnapshot>();
  s->version = ws_->take_version();
  s->dist.assign(key_count_, kNoRoute);
  next_.assign(key_count_, kNextNone);
  for (std::uint32_t k = 0; k < key_count_; ++k) {
    if (rng.below(2) == 0) continue;
    s->dist[k] = static_cast<std::uint16_t>(rng.below(2ULL * max_diameter_ + 2));
    next_[k] = static_cast<std::uint8_t>(rng.below(kPortCount + 1));
    ++s->entries;
  }
  current_ = std::move(s);
  used_ = {};
  need_full_ = true;
}

SnapshotPtr RoutingTable::garbage_snapshot(std::uint32_t key_count, std::uint16_t max_diameter,
                                           TableWorkspace& workspace, Rng& rng) {
  auto s = std::make_shared<DistSnapshot>();
  s->version = workspace.take_version();
  s->dist.assign(key_count, kNoRoute);
  for (std::uint32_t k = 0; k < key_count; ++k) {
    if (rng.below(2) == 0) continue;
    s->dist[k] = static_cast<std::uint16_t>(rng.below(2ULL * max_diameter + 2));
    ++s->entries;
  }
  return s;
}

bool RoutingTable::recompute(const PortInputs& inputs) {
  bool same_ports = true;
  for (std::size_t p = 0; p < kPortCount; ++p) same_ports &= (inputs[p] == nullptr) == (used_[p] == nullptr);
  if (need_full_ || !same_ports || !gather_changes(inputs)) return recompute_full(inputs);
  return apply_pending(inputs);
}

// Port `port`'s entry for `key` went from `before` to `after`. The best route so far
// (pending, or the current one) stays right unless that very port got worse; a
// better offer is taken at once, first port winning ties as in the full loop.
void RoutingTable::note_change(std::uint8_t port, std::uint32_t key, std::uint16_t before, std::uint16_t after) {
  if (key == self_.value) return;  // dist_i[i] = 0 whatever the neighbours say
  const std::uint16_t was = contribution(before);
  const std::uint16_t now = contribution(after);
  if (was == now) return;
  std::uint32_t& slot = ws_->slot_of_[key];
  if (slot == 0) {
    ws_->pending_.push_back({key, current_->dist[key], next_[key], false});
    slot = static_cast<std::uint32_t>(ws_->pending_.size());
  }
  TableWorkspace::Pending& p = ws_->pending_[slot - 1];
  if (p.rescan) return;
  if (now < was) {
    if (now < p.dist || (now == p.dist && port < p.next)) {
      p.dist = now;
      p.next = port;
    }
  } else if (p.next == port) {
    p.rescan = true;
  }
}

// Collects, per key, the effect of every input entry that changed since the last
// recompute. False when so much changed that a full recompute is cheaper.
bool RoutingTable::gather_changes(const PortInputs& inputs) {
  ws_->pending_.clear();
  const std::size_t limit = key_count_ / 4;
  for (std::uint8_t p = 0; p < kPortCount; ++p) {
    const DistSnapshot* now = inputs[p].get();
    const DistSnapshot* before = used_[p].get();
    if (now == nullptr || now->version == before->version) continue;
    if (now->diff_valid && now->base_version == before->version) {
      for (const DistChange& c : now->changes) note_change(p, c.key, c.before, c.after);
    } else {  // a broken chain (lost or reordered message): compare whole tables
      for (std::uint32_t k = 0; k < key_count_; ++k) {
        if (now->dist[k] != before->dist[k]) note_change(p, k, before->dist[k], now->dist[k]);
      }
    }
    if (ws_->pending_.size() > limit) {
      for (const auto& q : ws_->pending_) ws_->slot_of_[q.key] = 0;
      ws_->pending_.clear();
      return false;
    }
  }
  return true;
}

bool RoutingTable::apply_pending(const PortInputs& inputs) {
  used_ = inputs;
  if (ws_->pending_.empty()) return false;  // nothing changed: the round costs nothing
  std::array<const std::uint16_t*, kPortCount> src{};
  for (std::size_t p = 0; p < kPortCount; ++p) src[p] = inputs[p] ? inputs[p]->dist.data() : nullptr;
  const std::uint16_t* old = current_->dist.data();
  std::shared_ptr<DistSnapshot> s;
  bool next_changed = false;
  std::int64_t entries = current_->entries;
  for (TableWorkspace::Pending& q : ws_->pending_) {
    ws_->slot_of_[q.key] = 0;
    if (q.rescan) {  // lines 4-8 for this key alone
      q.dist = kNoRoute;
      q.next = kNextNone;
      for (std::uint8_t p = 0; p < kPortCount; ++p) {
        if (src[p] == nullptr) continue;
        const std::uint16_t c = contribution(src[p][q.key]);
        if (c < q.dist) {
          q.dist = c;
          q.next = p;
        }
      }
    }
    if (q.next != next_[q.key]) {
      next_[q.key] = q.next;
      next_changed = true;
    }
    if (q.dist == old[q.key]) continue;
    if (!s) {
      s = fresh_snapshot();
      s->dist.assign(old, old + key_count_);
      s->changes.clear();
    }
    entries += (q.dist != kNoRoute) - (old[q.key] != kNoRoute);
    s->changes.push_back({q.key, old[q.key], q.dist});
    s->dist[q.key] = q.dist;
  }
  ws_->pending_.clear();
  if (!s) return next_changed;
  publish(std::move(s), static_cast<std::uint32_t>(entries));
  return true;
}

bool RoutingTable::recompute_full(const PortInputs& inputs) {
  used_ = inputs;
  const bool was_derived = !need_full_;
  need_full_ = false;
  std::shared_ptr<DistSnapshot> s = fresh_snapshot();
  std::vector<std::uint16_t>& dist = s->dist;
  dist.assign(key_count_, kNoRoute);
  std::vector<std::uint8_t> next(key_count_, kNextNone);
  // Line 3 (clear, dist[i] = 0) is applied last: no neighbour entry can beat 0.
  for (std::uint8_t p = 0; p < kPortCount; ++p) {
    if (!inputs[p]) continue;
    const std::uint16_t* in = inputs[p]->dist.data();
    for (std::uint32_t k = 0; k < key_count_; ++k) {
      const std::uint16_t v = in[k];
      const auto c = static_cast<std::uint16_t>(v + 1);
      const bool better = v < max_diameter_ && c < dist[k];
      dist[k] = better ? c : dist[k];
      next[k] = better ? p : next[k];
    }
  }
  dist[self_.value] = 0;
  next[self_.value] = kNextSelf;

  const bool next_changed = next != next_;
  next_.swap(next);
  s->changes.clear();
  const auto& old = current_->dist;
  std::uint32_t entries = 0;
  for (std::uint32_t k = 0; k < key_count_; ++k) {
    entries += dist[k] != kNoRoute;
    if (dist[k] != old[k]) s->changes.push_back({k, old[k], dist[k]});
  }
  if (s->changes.empty()) {
    retired_.push_back(std::move(s));  // unused: keep the buffer for next time
    return next_changed || !was_derived;
  }
  publish(std::move(s), entries);
  return true;
}

// A snapshot to fill: a retired one of ours that no neighbour holds any more, or new.
std::shared_ptr<DistSnapshot> RoutingTable::fresh_snapshot() {
  for (auto it = retired_.begin(); it != retired_.end(); ++it) {
    if (it->use_count() == 1) {
      std::shared_ptr<DistSnapshot> s = std::move(*it);
      retired_.erase(it);
      return s;
    }
  }
  return std::make_shared<DistSnapshot>();
}

void RoutingTable::publish(std::shared_ptr<DistSnapshot> s, std::uint32_t entries) {
  s->version = ws_->take_version();
  s->base_version = current_->version;
  s->diff_valid = true;
  s->entries = entries;
  // The old snapshot may still be in flight or held by neighbours; it is reused only
  // once nobody else refers to it.
  if (retired_.size() < kMaxRetired) retired_.push_back(std::const_pointer_cast<DistSnapshot>(current_));
  current_ = std::move(s);
}

std::size_t RoutingTable::memory_bytes() const {
  auto snapshot_bytes = [](const DistSnapshot& s) {
    return sizeof(s) + s.dist.capacity() * sizeof(std::uint16_t) + s.changes.capacity() * sizeof(DistChange);
  };
  std::size_t b = sizeof(*this) + next_.capacity() + snapshot_bytes(*current_);
  for (const auto& r : retired_) b += snapshot_bytes(*r);
  return b;
}

}  // namespace afada
