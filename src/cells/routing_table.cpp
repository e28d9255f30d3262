#include "cells/routing_table.hpp"

#include <algorithm>
#include <stdexcept>

namespace afada {

RoutingTable::RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter,
                           VersionCounter& versions)
    : self_(self), key_count_(key_count), max_diameter_(max_diameter), versions_(&versions),
      dirty_mark_(key_count, 0) {
  if (self.value >= key_count) throw std::invalid_argument("RoutingTable: self id outside the key space");
  if (max_diameter == 0 || max_diameter > kMaxDiameterLimit) {
    throw std::invalid_argument("RoutingTable: max diameter must be in 1..65534");
  }
  reset_empty();
}

void RoutingTable::reset_empty() {
  auto s = std::make_shared<DistSnapshot>();
  s->version = versions_->take();
  s->dist.assign(key_count_, kNoRoute);
  current_ = std::move(s);
  next_.assign(key_count_, kNextNone);
  used_ = {};
  need_full_ = true;
}

void RoutingTable::corrupt(Rng& rng) {
  auto s = std::make_shared<DistSnapshot>();
  s->version = versions_->take();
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
                                           VersionCounter& versions, Rng& rng) {
  auto s = std::make_shared<DistSnapshot>();
  s->version = versions.take();
  s->dist.assign(key_count, kNoRoute);
  for (std::uint32_t k = 0; k < key_count; ++k) {
    if (rng.below(2) == 0) continue;
    s->dist[k] = static_cast<std::uint16_t>(rng.below(2ULL * max_diameter + 2));
    ++s->entries;
  }
  return s;
}

// dist_i[k] per lines 3-8 for one key: 0 for the cell itself, else one more than the
// best neighbour entry below D, the first port winning ties.
std::uint16_t RoutingTable::candidate(std::uint32_t k, const PortInputs& in, std::uint8_t& next_out) const {
  std::uint16_t best = kNoRoute;
  next_out = kNextNone;
  if (k == self_.value) {
    next_out = kNextSelf;
    return 0;
  }
  for (std::uint8_t p = 0; p < kPortCount; ++p) {
    if (!in[p]) continue;
    const std::uint16_t v = in[p]->dist[k];
    if (v >= max_diameter_) continue;
    const auto c = static_cast<std::uint16_t>(v + 1);
    if (c < best) {
      best = c;
      next_out = p;
    }
  }
  return best;
}

bool RoutingTable::recompute(const PortInputs& inputs) {
  bool same_ports = true;
  for (std::size_t p = 0; p < kPortCount; ++p) same_ports &= (inputs[p] == nullptr) == (used_[p] == nullptr);
  if (need_full_ || !same_ports) return recompute_full(inputs);
  collect_changed_inputs(inputs);
  if (dirty_keys_.size() > key_count_ / 4) {
    for (std::uint32_t k : dirty_keys_) dirty_mark_[k] = 0;
    dirty_keys_.clear();
    return recompute_full(inputs);
  }
  return recompute_keys(inputs);
}

// Keys whose input value differs between the snapshot used last time and now.
void RoutingTable::collect_changed_inputs(const PortInputs& inputs) {
  dirty_keys_.clear();
  auto mark = [this](std::uint32_t k) {
    if (dirty_mark_[k] == 0) {
      dirty_mark_[k] = 1;
      dirty_keys_.push_back(k);
    }
  };
  for (std::size_t p = 0; p < kPortCount; ++p) {
    const DistSnapshot* now = inputs[p].get();
    const DistSnapshot* before = used_[p].get();
    if (now == nullptr || now->version == before->version) continue;
    if (now->diff_valid && now->base_version == before->version) {
      for (std::uint32_t k : now->changed) mark(k);
    } else {
      for (std::uint32_t k = 0; k < key_count_; ++k) {
        if (now->dist[k] != before->dist[k]) mark(k);
      }
    }
  }
}

bool RoutingTable::recompute_keys(const PortInputs& inputs) {
  used_ = inputs;
  if (dirty_keys_.empty()) return false;  // nothing changed: the round costs nothing
  std::sort(dirty_keys_.begin(), dirty_keys_.end());
  std::vector<std::uint32_t> changed;
  bool next_changed = false;
  const auto& old = current_->dist;
  std::vector<std::pair<std::uint32_t, std::uint16_t>> new_values;
  for (std::uint32_t k : dirty_keys_) {
    dirty_mark_[k] = 0;
    std::uint8_t nx = kNextNone;
    const std::uint16_t d = candidate(k, inputs, nx);
    if (d != old[k]) new_values.emplace_back(k, d);
    if (nx != next_[k]) {
      next_[k] = nx;
      next_changed = true;
    }
  }
  dirty_keys_.clear();
  if (new_values.empty()) return next_changed;
  std::vector<std::uint16_t> dist(old);
  std::int64_t entries = current_->entries;
  changed.reserve(new_values.size());
  for (auto [k, d] : new_values) {
    entries += (d != kNoRoute) - (dist[k] != kNoRoute);
    dist[k] = d;
    changed.push_back(k);
  }
  publish(std::move(dist), std::move(changed), static_cast<std::uint32_t>(entries));
  return true;
}

bool RoutingTable::recompute_full(const PortInputs& inputs) {
  used_ = inputs;
  const bool was_derived = !need_full_;
  need_full_ = false;
  std::vector<std::uint16_t> dist(key_count_, kNoRoute);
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
  std::vector<std::uint32_t> changed;
  const auto& old = current_->dist;
  for (std::uint32_t k = 0; k < key_count_; ++k) {
    if (dist[k] != old[k]) changed.push_back(k);
  }
  if (changed.empty()) return next_changed || !was_derived;
  const auto entries = static_cast<std::uint32_t>(
      std::count_if(dist.begin(), dist.end(), [](std::uint16_t v) { return v != kNoRoute; }));
  publish(std::move(dist), std::move(changed), entries);
  return true;
}

void RoutingTable::publish(std::vector<std::uint16_t>&& dist, std::vector<std::uint32_t>&& changed,
                           std::uint32_t entries) {
  auto s = std::make_shared<DistSnapshot>();
  s->version = versions_->take();
  s->base_version = current_->version;
  s->diff_valid = true;
  s->changed = std::move(changed);
  s->dist = std::move(dist);
  s->entries = entries;
  current_ = std::move(s);
}

std::size_t RoutingTable::memory_bytes() const {
  return sizeof(*this) + next_.capacity() + dirty_mark_.capacity() +
         current_->dist.capacity() * sizeof(std::uint16_t) + current_->changed.capacity() * sizeof(std::uint32_t);
}

}  // namespace afada
