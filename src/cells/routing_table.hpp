// A cell's routing state for Algorithm 1 of Kameyama et al., "Active Modular
// Environment for Robot Navigation" (§III-A): dist_i (hop estimates to every cell id)
// and next_i (the port towards it).
//
// Data layout, not semantics, is optimised here (docs/routing.md): dist is a dense
// array of uint16 over the whole id space, published as an immutable shared
// snapshot (the broadcast of line 2 shares it with every receiver) that also lists
// which entries changed since the sender's previous one. A recompute then touches
// only the keys whose inputs changed. The result is always exactly what lines 3-8
// compute from scratch (tests/test_routing_table.cpp checks it against a literal
// transcription).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/ids.hpp"
#include "core/rng.hpp"

namespace afada {

inline constexpr std::uint16_t kNoRoute = 0xFFFF;  // "k is not in dist_i.keys"
inline constexpr std::uint16_t kMaxDiameterLimit = 0xFFFE;

// next_i[k] as stored: a port index 0-3 (Direction), the cell itself, or none.
inline constexpr std::uint8_t kNextSelf = 4;
inline constexpr std::uint8_t kNextNone = 0xFF;

// One entry that differs between a snapshot and the one it was derived from.
struct DistChange {
  std::uint32_t key;
  std::uint16_t before;
  std::uint16_t after;
};

// One published dist_i. Immutable while shared.
struct DistSnapshot {
  std::uint64_t version = 0;       // unique in the run (TableWorkspace)
  std::uint64_t base_version = 0;  // the snapshot this one was derived from
  bool diff_valid = false;         // `changes` lists every key differing from base
  std::vector<DistChange> changes;
  std::vector<std::uint16_t> dist;  // indexed by CellId; kNoRoute = absent
  std::uint32_t entries = 0;        // keys present (sets the message's wire size)
};

using SnapshotPtr = std::shared_ptr<const DistSnapshot>;
using PortInputs = std::array<SnapshotPtr, kPortCount>;  // null: port not usable

// Shared by all tables of one run (the simulation is single-threaded): snapshot
// versions and the scratch space of a recompute, so that a cell holds no
// per-key scratch of its own.
class TableWorkspace {
 public:
  std::uint64_t take_version() { return next_version_++; }
  std::uint64_t versions_taken() const { return next_version_ - 1; }

 private:
  friend class RoutingTable;
  struct Pending {
    std::uint32_t key;
    std::uint16_t dist;
    std::uint8_t next;
    bool rescan;  // the route's own port got worse: take the min over all ports
  };
  std::uint64_t next_version_ = 1;
  std::vector<std::uint32_t> slot_of_;  // key -> index + 1 into pending_, 0 = none
  std::vector<Pending> pending_;
};

class RoutingTable {
 public:
  RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter, TableWorkspace& workspace);

  // Algorithm 1, lines 3-8, over the latest tables of the usable neighbours, in port
  // order N, E, S, W (the first strictly shorter route wins). Returns whether dist
  // or next changed.
  bool recompute(const PortInputs& inputs);

  // dist_i as it stands: what the next broadcast (line 2) sends.
  const SnapshotPtr& published() const { return current_; }
  std::uint16_t dist(CellId k) const { return current_->dist[k.value]; }
  std::uint8_t next(CellId k) const { return next_[k.value]; }
  const std::vector<std::uint16_t>& dist_array() const { return current_->dist; }
  const std::vector<std::uint8_t>& next_array() const { return next_; }
  std::uint32_t key_count() const { return key_count_; }
  std::uint16_t max_diameter() const { return max_diameter_; }
  CellId self() const { return self_; }

  // The state of a cell that has computed nothing yet: no entries at all.
  void reset_empty();
  // Arbitrary garbage, as after memory corruption: random distances (some >= D),
  // random next ports, for random keys including ids that hold no cell.
  void corrupt(Rng& rng);
  // A garbage table as if received from a neighbour before the run started.
  static SnapshotPtr garbage_snapshot(std::uint32_t key_count, std::uint16_t max_diameter,
                                      TableWorkspace& workspace, Rng& rng);

  // Bytes held by this table alone (next_ and its snapshots), for reports.
  std::size_t memory_bytes() const;

 private:
  // What port p's entry contributes to dist_i[k]: dist_j[k] + 1, or kNoRoute at >= D.
  std::uint16_t contribution(std::uint16_t v) const {
    return v < max_diameter_ ? static_cast<std::uint16_t>(v + 1) : kNoRoute;
  }
  bool recompute_full(const PortInputs& inputs);
  bool gather_changes(const PortInputs& inputs);
  void note_change(std::uint8_t port, std::uint32_t key, std::uint16_t before, std::uint16_t after);
  bool apply_pending(const PortInputs& inputs);
  std::shared_ptr<DistSnapshot> fresh_snapshot();
  void publish(std::shared_ptr<DistSnapshot> s, std::uint32_t entries);

  CellId self_;
  std::uint32_t key_count_;
  std::uint16_t max_diameter_;
  TableWorkspace* ws_;

  SnapshotPtr current_;
  std::vector<std::uint8_t> next_;
  PortInputs used_;        // the inputs of the last recompute
  bool need_full_ = true;  // state not derived from `used_` (start, corruption)
  // Snapshots this table published before; their buffers are reused once no
  // neighbour holds them (use_count 1), so a round allocates nothing.
  static constexpr std::size_t kMaxRetired = 3;
  std::vector<std::shared_ptr<DistSnapshot>> retired_;
};

}  // namespace afada
