// A cell's routing state for Algorithm 1 of Kameyama et al., "Active Modular
// Environment for Robot Navigation" (§III-A): dist_i (hop estimates to every cell id,
// or only to the destinations a scenario uses, TableWorkspace::restrict_keys) and
// next_i (the port towards it).
//
// Data layout, not semantics, is optimised here (docs/routing.md):
//  - one 16-bit word per key packs dist (13 bits) and next (3 bits), so that the
//    paper's "first neighbour with a strictly shorter route wins" is a plain
//    numeric minimum over (dist + 1) << 3 | port;
//  - the table is published as an immutable shared snapshot (the broadcast of
//    line 2 shares it with every receiver, which reads only the dist bits), listing
//    the entries that changed since the sender's previous snapshot;
//  - a recompute touches only the keys whose inputs changed.
// The result is always exactly what lines 3-8 compute from scratch
// (tests/test_routing_table.cpp checks it against a literal transcription).
#pragma once

#include <array>
#include <atomic>
#include <boost/smart_ptr/intrusive_ptr.hpp>
#include <cstdint>
#include <memory>
#include <memory_resource>
#include <optional>
#include <vector>

#include "core/block_pool.hpp"
#include "core/ids.hpp"
#include "core/rng.hpp"

namespace afada {

inline constexpr std::uint16_t kNoRoute = 0xFFFF;         // dist(k) when k is not in dist_i.keys
inline constexpr std::uint16_t kMaxDiameterLimit = 8190;  // largest D the 13 dist bits hold

// next_i[k] as reported by next(): a port index 0-3 (Direction), the cell itself, or none.
inline constexpr std::uint8_t kNextSelf = 4;
inline constexpr std::uint8_t kNextNone = 0xFF;

// The packed word: dist << 3 | next code (0-3 port, 4 self, 7 none); 0xFFFF = absent.
using RouteWord = std::uint16_t;
inline constexpr RouteWord kAbsentWord = 0xFFFF;
constexpr std::uint16_t word_dist(RouteWord w) {
  return w == kAbsentWord ? kNoRoute : static_cast<std::uint16_t>(w >> 3U);
}
constexpr std::uint8_t word_next(RouteWord w) {
  return w == kAbsentWord || (w & 7U) == 7U ? kNextNone : static_cast<std::uint8_t>(w & 7U);
}

// One entry that differs between a snapshot and the one it was derived from.
struct RouteChange {
  std::uint32_t key;  // storage index (TableWorkspace::slot_of), not the CellId
  RouteWord before;
  RouteWord after;
};

// One published table. Immutable while shared; receivers read only word_dist().
// Counted atomically: with the recompute pipeline (cells/recompute_pipeline.hpp)
// the side thread retires a cell's old snapshots while the caller's thread delivers
// copies of them. Only the owner writes a buffer, and only while it holds the sole
// reference (use_count() == 1), which no other thread can then gain.
struct RouteSnapshot {
  // `words` of key_count entries live in `memory` (TableWorkspace::word_memory).
  explicit RouteSnapshot(std::pmr::memory_resource* memory = std::pmr::get_default_resource()) : words(memory) {}

  std::uint64_t version = 0;       // unique in the run (see RoutingTable::publish)
  std::uint64_t base_version = 0;  // the snapshot this one was derived from
  bool diff_valid = false;         // `changes` lists every key differing from base
  std::vector<RouteChange> changes;
  std::pmr::vector<RouteWord> words;  // indexed by storage index (TableWorkspace::slot_of)
  std::uint32_t present = 0;          // keys with a route (sets the message's wire size)

  std::uint32_t use_count() const { return refs_.load(std::memory_order_acquire); }
  friend void intrusive_ptr_add_ref(const RouteSnapshot* s) { s->refs_.fetch_add(1, std::memory_order_relaxed); }
  friend void intrusive_ptr_release(const RouteSnapshot* s) {
    if (s->refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) delete s;
  }

 private:
  alignas(64) mutable std::atomic<std::uint32_t> refs_{0};
};

using SnapshotPtr = boost::intrusive_ptr<const RouteSnapshot>;
using SnapshotBuffer = boost::intrusive_ptr<RouteSnapshot>;  // one being written, not yet published
using PortInputs = std::array<SnapshotPtr, kPortCount>;      // null: port not usable

// Shared by all tables of one run: snapshot versions and the storage order of
// keys. A recompute's scratch space is per thread (routing_table.cpp), so that a
// cell holds no per-key scratch of its own and two threads may recompute the
// tables of different cells at once.
class TableWorkspace {
 public:
  // A version for a snapshot no cell publishes (garbage, empty tables): the top bit
  // set, so that it never equals a cell's own (take_version_of).
  std::uint64_t take_version() { return kSharedVersion | next_version_++; }
  // The next version a cell at storage index `slot` publishes: only that cell's
  // recompute takes it, so cells on two threads never take the same counter. It
  // survives the cell (a cell plugged in again goes on from where it stopped).
  // Indexed by the cell's id, not its slot: a cell that is no key has none.
  std::uint64_t take_version_of(CellId cell) {
    return static_cast<std::uint64_t>(cell.value + 1) << 32U | ++published_[cell.value];
  }

  // Stores the keys of a width x height grid in Morton (Z) order, so that the keys
  // of nearby cells, which change together as routes spread, share cache lines.
  // A storage permutation only: no result depends on it. Identity if never set.
  void use_grid_order(int width, int height);
  // Destination-restricted tables (docs/routing.md): of the `id_count` ids only
  // `keys` are keys, in the order use_grid_order set (identity if it was not
  // called). Algorithm 1 treats every key on its own, so each key's entries are
  // exactly those of the full tables; the other ids have no entry anywhere. Their
  // slot_of() is the slot after the keys, which every table holds absent, so that
  // a lookup of any id needs no test. Before any table is made.
  void restrict_keys(std::uint32_t id_count, const std::vector<CellId>& keys);
  std::uint32_t slot_of(std::uint32_t id) const { return slot_of_id_[id]; }
  std::uint32_t id_of(std::uint32_t slot) const { return id_of_slot_[slot]; }
  bool is_key(std::uint32_t id) const { return slot_of_id_[id] < id_of_slot_.size(); }
  std::uint32_t key_count() const { return static_cast<std::uint32_t>(id_of_slot_.size()); }
  std::uint32_t id_count() const { return static_cast<std::uint32_t>(slot_of_id_.size()); }
  // Words of one table: the keys, and the always-absent one of restricted tables.
  std::uint32_t word_count() const { return key_count() + (restricted_ ? 1U : 0U); }
  // The keys in increasing id order (every id when not restricted).
  const std::vector<std::uint32_t>& keys_by_id() const { return keys_by_id_; }

  // Where the tables' word arrays live: a pool of blocks of exactly one table's
  // words (core/block_pool.hpp), set up with the key space. Everything allocated
  // from it must be freed before the workspace is destroyed.
  std::pmr::memory_resource* word_memory() { return words_ ? words_.get() : std::pmr::get_default_resource(); }
  // The table of a cell that has computed nothing yet (no entries at all), one for
  // every such table: never written, as the workspace holds it too.
  const SnapshotPtr& empty_snapshot();
  // Whether `s` is that shared snapshot: a table neither keeps it for reuse nor
  // counts its bytes.
  bool is_empty_snapshot(const RouteSnapshot* s) const { return s != nullptr && s == empty_.get(); }
  // A snapshot with room for one table's words in word_memory(), none filled in.
  SnapshotBuffer new_snapshot() {
    auto s = SnapshotBuffer(new RouteSnapshot(word_memory()));
    s->words.reserve(word_count());
    return s;
  }

 private:
  friend class RoutingTable;
  static constexpr std::uint64_t kSharedVersion = 1ULL << 63U;
  void ensure_order(std::uint32_t key_count);

  std::uint64_t next_version_ = 1;
  std::vector<std::uint32_t> slot_of_id_;
  std::vector<std::uint32_t> id_of_slot_;
  std::vector<std::uint32_t> keys_by_id_;
  bool restricted_ = false;
  std::vector<std::uint32_t> published_;  // per cell id: versions taken by its cell
  std::unique_ptr<BlockPool> words_;
  SnapshotPtr empty_;  // after words_, whose block it holds (destroyed first)
};

// A recompute's scratch space (one per thread, see routing_table.cpp).
struct RecomputeScratch {
  std::vector<std::uint8_t> marked;   // per storage index: listed in this round's changes (all 0 between rounds)
  std::vector<std::uint32_t> rescan;  // keys whose best port got worse
};

class RoutingTable {
 public:
  RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter, TableWorkspace& workspace);

  // Algorithm 1, lines 3-8, over the latest tables of the usable neighbours, in port
  // order N, E, S, W (the first strictly shorter route wins). Returns whether dist
  // or next changed. Tables of different cells may be recomputed on different
  // threads at once, as long as nothing else touches them meanwhile. Nothing of
  // `inputs` is kept (see UsedInput): the caller holds them for the call only.
  bool recompute(const PortInputs& inputs);
  // Whether recompute() over these snapshots (null: port not usable) would return
  // at once, nothing changed: the same snapshots as the last time.
  bool same_inputs(const std::array<const RouteSnapshot*, kPortCount>& inputs) const {
    if (need_full_) return false;
    // The addresses first: in the common case one differs and no snapshot is read.
    for (std::size_t p = 0; p < kPortCount; ++p) {
      if (used_[p].at != inputs[p]) return false;
    }
    for (std::size_t p = 0; p < kPortCount; ++p) {
      if (inputs[p] != nullptr && inputs[p]->version != used_[p].version) return false;
    }
    return true;
  }

  // The table as it stands: what the next broadcast (line 2) sends.
  const SnapshotPtr& published() const { return current_; }
  // Of any cell id: an id that is no key has no route (kNoRoute, kNextNone).
  std::uint16_t dist(CellId k) const { return word_dist(current_->words[ws_->slot_of(k.value)]); }
  std::uint8_t next(CellId k) const;
  // dist and next of every cell id, in the plain encodings above (for checkers);
  // ids that are no key are absent.
  void export_tables(std::vector<std::uint16_t>& dist, std::vector<std::uint8_t>& next) const;
  // The CellId stored at a storage index (RouteChange::key).
  CellId id_at(std::uint32_t slot) const { return CellId{ws_->id_of(slot)}; }
  // Keys: storage indices 0 to key_count() - 1.
  std::uint32_t key_count() const { return key_count_; }
  std::uint16_t max_diameter() const { return max_diameter_; }
  CellId self() const { return self_; }

  // The state of a cell that has computed nothing yet: no entries at all.
  void reset_empty();
  // Arbitrary garbage, as after memory corruption: random distances (some >= D),
  // random next ports, for random keys including ids that hold no cell.
  void corrupt(Rng& rng);
  // A garbage table as if received from a neighbour before the run started.
  static SnapshotPtr garbage_snapshot(std::uint32_t key_count, std::uint16_t max_diameter, TableWorkspace& workspace,
                                      Rng& rng);

  // Bytes held by this table alone (its snapshots), for reports.
  std::size_t memory_bytes() const;

 private:
  // Port p's offer for a key from its neighbour's word: (dist + 1) << 3 | p, or
  // absent when dist >= D. Smaller offers win; equal dists go to the lower port.
  RouteWord offer(RouteWord w, std::uint8_t port) const {
    // (w >> 3) is the dist, and 8191 for an absent word: never below D (at most 8190).
    return (w >> 3U) < max_diameter_ ? static_cast<RouteWord>(((w >> 3U) + 1U) << 3U | port) : kAbsentWord;
  }
  bool recompute_full(const PortInputs& inputs);
  std::optional<bool> recompute_changes(const PortInputs& inputs, RecomputeScratch& scratch);
  SnapshotBuffer copy_of_current();
  SnapshotBuffer fresh_snapshot();
  void publish(SnapshotBuffer s, std::uint32_t present);
  void retire(SnapshotBuffer s);

  CellId self_;
  std::uint32_t self_slot_ = 0;  // storage index of self_ (key_count_ or more: self_ is no key)
  std::uint32_t key_count_;
  std::uint32_t word_count_ = 0;  // TableWorkspace::word_count()
  std::uint16_t max_diameter_;
  TableWorkspace* ws_;

  SnapshotPtr current_;
  // An input of the last recompute, remembered without holding on to it: its
  // address, for a quick test, and its version, which tells it from a later snapshot
  // at the same address (versions are unique in the run). So no neighbour's
  // snapshot is kept alive by this table: its owner may reuse the buffer as soon as
  // the messages that carried it have been replaced (with the recompute pipeline,
  // usually by the time it recomputes: one diff to replay instead of two).
  struct UsedInput {
    const RouteSnapshot* at = nullptr;  // never dereferenced
    std::uint64_t version = 0;
  };
  void remember(const PortInputs& inputs) {
    for (std::size_t p = 0; p < kPortCount; ++p) used_[p] = {inputs[p].get(), inputs[p] ? inputs[p]->version : 0};
  }
  std::array<UsedInput, kPortCount> used_{};  // the inputs of the last recompute
  bool need_full_ = true;                     // state not derived from `used_` (start, corruption)
  // Snapshots this table published before (never the workspace's shared empty
  // one); once no neighbour holds one (use_count 1) its buffer is brought up to
  // date by replaying diffs instead of a copy.
  static constexpr std::size_t kMaxRetired = 2;  // enough: the one two diffs behind is free
  std::vector<SnapshotBuffer> retired_;
};

}  // namespace afada
