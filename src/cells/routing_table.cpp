#include "cells/routing_table.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace afada {

namespace {
constexpr RouteWord kSelfWord = kNextSelf;  // dist 0, next = self
RouteWord pack(std::uint64_t dist, std::uint64_t code) { return static_cast<RouteWord>(dist << 3U | code); }

// This thread's scratch space, sized for `key_count` keys.
RecomputeScratch& scratch_for(std::uint32_t key_count) {
  thread_local RecomputeScratch scratch;
  if (scratch.marked.size() < key_count) scratch.marked.resize(key_count, 0);
  return scratch;
}
}  // namespace

void TableWorkspace::use_grid_order(int width, int height) {
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  auto morton = [](std::uint32_t x, std::uint32_t y) {
    std::uint64_t code = 0;
    for (unsigned b = 0; b < 16; ++b) {
      code |= static_cast<std::uint64_t>((x >> b) & 1U) << (2 * b);
      code |= static_cast<std::uint64_t>((y >> b) & 1U) << (2 * b + 1);
    }
    return code;
  };
  id_of_slot_.resize(n);
  for (std::uint32_t id = 0; id < n; ++id) id_of_slot_[id] = id;
  const auto w = static_cast<std::uint32_t>(width);
  std::stable_sort(id_of_slot_.begin(), id_of_slot_.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return morton(a % w, a / w) < morton(b % w, b / w); });
  slot_of_id_.resize(n);
  for (std::uint32_t s = 0; s < n; ++s) slot_of_id_[id_of_slot_[s]] = s;
}

void TableWorkspace::restrict_keys(std::uint32_t id_count, const std::vector<CellId>& keys) {
  if (words_) throw std::logic_error("TableWorkspace::restrict_keys: tables already made");
  if (slot_of_id_.empty()) {
    slot_of_id_.resize(id_count);
    id_of_slot_.resize(id_count);
    for (std::uint32_t k = 0; k < id_count; ++k) slot_of_id_[k] = id_of_slot_[k] = k;
  }
  if (slot_of_id_.size() != id_count) throw std::invalid_argument("TableWorkspace: id space differs from the order's");
  std::vector<bool> key(id_count, false);
  for (CellId k : keys) {
    if (k.value >= id_count) throw std::invalid_argument("TableWorkspace::restrict_keys: key outside the id space");
    key[k.value] = true;
  }
  std::vector<std::uint32_t> order;
  for (const std::uint32_t id : id_of_slot_) {
    if (key[id]) order.push_back(id);
  }
  id_of_slot_ = std::move(order);
  const auto absent = static_cast<std::uint32_t>(id_of_slot_.size());
  slot_of_id_.assign(id_count, absent);
  for (std::uint32_t s = 0; s < absent; ++s) slot_of_id_[id_of_slot_[s]] = s;
  keys_by_id_.clear();
  for (std::uint32_t id = 0; id < id_count; ++id) {
    if (key[id]) keys_by_id_.push_back(id);
  }
  restricted_ = true;
}

void TableWorkspace::ensure_order(std::uint32_t key_count) {
  if (slot_of_id_.empty()) {
    slot_of_id_.resize(key_count);
    id_of_slot_.resize(key_count);
    for (std::uint32_t k = 0; k < key_count; ++k) slot_of_id_[k] = id_of_slot_[k] = k;
  }
  if (id_of_slot_.size() != key_count)
    throw std::invalid_argument("RoutingTable: key space differs from the workspace's");
  if (keys_by_id_.empty() && !restricted_) {
    keys_by_id_.resize(key_count);
    for (std::uint32_t k = 0; k < key_count; ++k) keys_by_id_[k] = k;
  }
  if (published_.size() < slot_of_id_.size()) published_.resize(slot_of_id_.size(), 0);
  if (!words_) words_ = std::make_unique<BlockPool>(word_count() * sizeof(RouteWord));
}

RoutingTable::RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter, TableWorkspace& workspace)
    : self_(self), key_count_(key_count), max_diameter_(max_diameter), ws_(&workspace) {
  if (max_diameter == 0 || max_diameter > kMaxDiameterLimit) {
    throw std::invalid_argument("RoutingTable: max diameter must be in 1..8190");
  }
  ws_->ensure_order(key_count);
  if (self.value >= ws_->id_count()) throw std::invalid_argument("RoutingTable: self id outside the id space");
  word_count_ = ws_->word_count();
  self_slot_ = ws_->slot_of(self.value);
  reset_empty();
}

std::uint8_t RoutingTable::next(CellId k) const { return word_next(current_->words[ws_->slot_of(k.value)]); }

void RoutingTable::export_tables(std::vector<std::uint16_t>& dist, std::vector<std::uint8_t>& next) const {
  dist.assign(ws_->id_count(), kNoRoute);
  next.assign(ws_->id_count(), kNextNone);
  const RouteWord* w = current_->words.data();
  for (std::uint32_t s = 0; s < key_count_; ++s) {
    const std::uint32_t id = ws_->id_of(s);
    dist[id] = word_dist(w[s]);
    next[id] = word_next(w[s]);
  }
}

const SnapshotPtr& TableWorkspace::empty_snapshot() {
  if (!empty_) {
    SnapshotBuffer s = new_snapshot();
    s->version = take_version();
    s->words.assign(word_count(), kAbsentWord);
    empty_ = std::move(s);
  }
  return empty_;
}

void RoutingTable::reset_empty() {
  current_ = ws_->empty_snapshot();
  used_ = {};
  need_full_ = true;
}

void RoutingTable::corrupt(Rng& rng) {
  current_ = garbage_snapshot(key_count_, max_diameter_, *ws_, rng);
  used_ = {};
  need_full_ = true;
}

SnapshotPtr RoutingTable::garbage_snapshot(std::uint32_t key_count, std::uint16_t max_diameter,
                                           TableWorkspace& workspace, Rng& rng) {
  workspace.ensure_order(key_count);
  SnapshotBuffer s = workspace.new_snapshot();
  s->version = workspace.take_version();
  s->words.assign(workspace.word_count(), kAbsentWord);
  // Drawn in id order: the garbage is the same in any storage order.
  for (const std::uint32_t k : workspace.keys_by_id()) {
    if (rng.below(2) == 0) continue;
    const auto d = std::min<std::uint64_t>(rng.below(2ULL * max_diameter + 2), kMaxDiameterLimit);
    s->words[workspace.slot_of(k)] = pack(d, rng.below(kPortCount + 1));
    ++s->present;
  }
  return s;
}

bool RoutingTable::recompute(const PortInputs& inputs) {
  // The same snapshots as last time give the same table (the common case once the
  // tables have converged): not even their words need be read.
  std::array<const RouteSnapshot*, kPortCount> raw{};
  bool same_ports = true;
  for (std::size_t p = 0; p < kPortCount; ++p) {
    raw[p] = inputs[p].get();
    same_ports &= (raw[p] == nullptr) == (used_[p].at == nullptr);
  }
  if (same_inputs(raw)) return false;
  if (!need_full_ && same_ports) {
    if (const std::optional<bool> changed = recompute_changes(inputs, scratch_for(key_count_))) return *changed;
  }
  remember(inputs);
  return recompute_full(inputs);
}

// Lines 3-8 for the keys whose inputs changed, written straight into a copy of
// the current table. For each changed offer of port p for key k, against the word
// w the copy holds for k so far:
//  - a better offer than w wins (the first strictly shorter route: offers of
//    different ports never tie, their low bits differ);
//  - a worse offer from the port w came from (w == its old offer) leaves k to a
//    fresh minimum over all ports once every change is in;
//  - any other worse offer changes nothing: w beats it.
// Every port's other offers are unchanged, and none beat w (the table was derived
// from used_), so this gives exactly the minimum of line 5 over the new inputs.
// Nothing (and nothing touched) when so much changed that a full recompute is
// cheaper; else whether the table changed, and used_ remembers `inputs`.
std::optional<bool> RoutingTable::recompute_changes(const PortInputs& inputs, RecomputeScratch& scratch) {
  std::size_t changes = 0;
  for (std::uint8_t p = 0; p < kPortCount; ++p) {
    const RouteSnapshot* now = inputs[p].get();
    if (now == nullptr || now->version == used_[p].version) continue;
    // A broken chain (a lost or reordered message): as dear as a full recompute.
    if (!now->diff_valid || now->base_version != used_[p].version) return std::nullopt;
    changes += now->changes.size();
    __builtin_prefetch(now->changes.data());  // cold: the neighbour wrote it a round ago
  }
  if (changes > key_count_ / 4) return std::nullopt;
  if (changes == 0) {  // new snapshots, the same tables
    remember(inputs);
    return false;
  }
  SnapshotBuffer s = copy_of_current();
  RouteWord* w = s->words.data();
  std::uint8_t* marked = scratch.marked.data();
  std::vector<RouteChange>& touched = s->changes;  // (key, word before), the after filled in below
  std::vector<std::uint32_t>& rescan = scratch.rescan;
  rescan.clear();
  const auto change = [&](std::uint8_t p, std::uint32_t k, RouteWord before, RouteWord after) {
    const RouteWord was = offer(before, p);
    const RouteWord now = offer(after, p);
    if (was == now || k == self_slot_) return;  // dist_i[i] = 0 whatever the neighbours say
    RouteWord& word = w[k];
    if (now >= word && word != was) return;
    if (marked[k] == 0) {
      touched.push_back({k, word, kAbsentWord});  // the after filled in below
      marked[k] = 1;
    }
    if (now < word) {
      word = now;
    } else {
      rescan.push_back(k);
    }
  };
  try {
    for (std::uint8_t p = 0; p < kPortCount; ++p) {
      const RouteSnapshot* now = inputs[p].get();
      if (now == nullptr || now->version == used_[p].version) continue;
      // The words are cold too, and scattered: ask for each a few changes ahead.
      constexpr std::size_t kAhead = 8;
      const RouteChange* c = now->changes.data();
      const std::size_t n = now->changes.size();
      for (std::size_t i = 0; i < n; ++i) {
        if (i + kAhead < n) __builtin_prefetch(w + c[i + kAhead].key, 1);
        change(p, c[i].key, c[i].before, c[i].after);
      }
    }
  } catch (...) {  // the scratch is this thread's for good: leave it clean
    for (const RouteChange& c : touched) marked[c.key] = 0;
    throw;
  }
  for (const std::uint32_t k : rescan) {  // the route's own port got worse: lines 4-8 for this key alone
    RouteWord best = kAbsentWord;
    for (std::uint8_t p = 0; p < kPortCount; ++p) {
      if (inputs[p]) best = std::min(best, offer(inputs[p]->words[k], p));
    }
    w[k] = best;
  }
  std::int64_t present = current_->present;
  std::size_t kept = 0;
  for (RouteChange& c : touched) {
    marked[c.key] = 0;
    c.after = w[c.key];
    if (c.after == c.before) continue;
    present += (c.after != kAbsentWord) - (c.before != kAbsentWord);
    touched[kept++] = c;
  }
  touched.resize(kept);
  remember(inputs);
  if (kept == 0) {
    s->version = 0;  // the same words as current_, but no published version: never a replay base
    retire(std::move(s));
    return false;
  }
  publish(std::move(s), static_cast<std::uint32_t>(present));
  return true;
}

bool RoutingTable::recompute_full(const PortInputs& inputs) {
  need_full_ = false;
  SnapshotBuffer s = fresh_snapshot();
  std::pmr::vector<RouteWord>& w = s->words;
  w.assign(word_count_, kAbsentWord);
  for (std::uint8_t p = 0; p < kPortCount; ++p) {
    if (!inputs[p]) continue;
    const RouteWord* in = inputs[p]->words.data();
    for (std::uint32_t k = 0; k < key_count_; ++k) w[k] = std::min(w[k], offer(in[k], p));
  }
  // Line 3: dist_i[i] = 0, next_i[i] = i (no offer beats it), if i is a key.
  if (self_slot_ < key_count_) w[self_slot_] = kSelfWord;

  s->changes.clear();
  const RouteWord* old = current_->words.data();
  std::uint32_t present = 0;
  for (std::uint32_t k = 0; k < key_count_; ++k) {
    present += w[k] != kAbsentWord;
    if (w[k] != old[k]) s->changes.push_back({k, old[k], w[k]});
  }
  if (s->changes.empty()) {
    s->version = 0;        // its content is no published version: never a replay base
    retire(std::move(s));  // unused: keep the buffer for next time
    return false;
  }
  publish(std::move(s), present);
  return true;
}

// A private copy of the current table to edit. The snapshot one diff behind is
// the one the neighbours held until this round's broadcast reaches them: still
// held when the recompute runs at once, usually free by the time the pipeline's
// side thread gets to it. The one two behind is free. So the newest free retired
// buffer is caught up by replaying the diffs of the snapshots published after it
// (all in retired_ or current_); only if that chain is broken is the table copied
// whole.
SnapshotBuffer RoutingTable::copy_of_current() {
  auto find = [this](std::uint64_t version) -> const RouteSnapshot* {
    for (const auto& r : retired_) {
      if (r->version == version) return r.get();
    }
    return nullptr;
  };
  for (auto it = retired_.rbegin(); it != retired_.rend(); ++it) {  // the newest first: fewest diffs behind
    if ((*it)->use_count() != 1) continue;
    const std::uint64_t from = (*it)->version;
    std::array<const RouteSnapshot*, kMaxRetired + 1> chain{};
    std::size_t n = 0;
    const RouteSnapshot* x = current_.get();
    while (x != nullptr && x->diff_valid && n < chain.size()) {
      chain[n++] = x;
      if (x->base_version == from) break;
      x = find(x->base_version);
    }
    if (n == 0 || chain[n - 1]->base_version != from || !chain[n - 1]->diff_valid) continue;
    SnapshotBuffer s = std::move(*it);
    retired_.erase(std::next(it).base());
    for (std::size_t i = n; i-- > 0;) {
      for (const RouteChange& c : chain[i]->changes) s->words[c.key] = c.after;
    }
    s->changes.clear();
    return s;
  }
  SnapshotBuffer s = fresh_snapshot();
  s->words.assign(current_->words.begin(), current_->words.end());
  s->changes.clear();
  return s;
}

// A snapshot buffer to fill from scratch: a retired one nobody holds, or new.
SnapshotBuffer RoutingTable::fresh_snapshot() {
  for (auto it = retired_.begin(); it != retired_.end(); ++it) {
    if ((*it)->use_count() == 1) {
      SnapshotBuffer s = std::move(*it);
      retired_.erase(it);
      return s;
    }
  }
  return ws_->new_snapshot();
}

void RoutingTable::publish(SnapshotBuffer s, std::uint32_t present) {
  s->version = ws_->take_version_of(self_);
  s->base_version = current_->version;
  s->diff_valid = true;
  s->present = present;
  // The old snapshot may still be in flight or held by neighbours; it is reused only
  // once nobody else refers to it.
  retire(boost::const_pointer_cast<RouteSnapshot>(current_));
  current_ = std::move(s);
}

// Keeps at most kMaxRetired buffers, the newest: an old one pinned for long (say,
// by a neighbour that crashed holding it) must not block newer ones forever. The
// shared empty snapshot is never kept: the workspace holds it, so it could never
// be reused and would only take a retired buffer's place.
void RoutingTable::retire(SnapshotBuffer s) {
  if (ws_->is_empty_snapshot(s.get())) return;
  if (retired_.size() >= kMaxRetired) retired_.erase(retired_.begin());
  retired_.push_back(std::move(s));
}

std::size_t RoutingTable::memory_bytes() const {
  auto snapshot_bytes = [](const RouteSnapshot& s) {
    return sizeof(s) + s.words.capacity() * sizeof(RouteWord) + s.changes.capacity() * sizeof(RouteChange);
  };
  std::size_t b = sizeof(*this);
  if (!ws_->is_empty_snapshot(current_.get())) b += snapshot_bytes(*current_);  // the workspace's
  for (const auto& r : retired_) b += snapshot_bytes(*r);
  return b;
}

}  // namespace afada
