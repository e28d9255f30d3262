// A cell's routing state for Algorithm 1 of Kameyama et al., "Active Modular
// Environment for Robot Navigation" (§III-A): dist_i (hop estimates to every cell id)
// and next_i (the port towards it).
//
// Data layout, not semantics, is optimised here (docs/routing.md): dist is a dense
// array of uint16 over the whole id space, published as an immutable shared
// snapshot (the broadcast of line 2 shares it with every receiver), and a recompute
// touches only the keys whose inputs changed since the last one. The result is
// always exactly what lines 3-8 compute from scratch.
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

// One published dist_i. Immutable once shared.
struct DistSnapshot {
  std::uint64_t version = 0;       // unique in the run (see VersionCounter)
  std::uint64_t base_version = 0;  // the snapshot this one was derived from
  bool diff_valid = false;         // `changed` lists every key differing from base
  std::vector<std::uint32_t> changed;
  std::vector<std::uint16_t> dist;  // indexed by CellId; kNoRoute = absent
  std::uint32_t entries = 0;        // keys present (sets the message's wire size)
};

// Hands out snapshot versions; one per run, shared by all cells.
struct VersionCounter {
  std::uint64_t next = 1;
  std::uint64_t take() { return next++; }
};

using SnapshotPtr = std::shared_ptr<const DistSnapshot>;
using PortInputs = std::array<SnapshotPtr, kPortCount>;  // null: port not usable

class RoutingTable {
 public:
  RoutingTable(CellId self, std::uint32_t key_count, std::uint16_t max_diameter, VersionCounter& versions);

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
                                      VersionCounter& versions, Rng& rng);

  // Bytes held by this table alone (next_ and its share of snapshots), for reports.
  std::size_t memory_bytes() const;

 private:
  std::uint16_t candidate(std::uint32_t k, const PortInputs& in, std::uint8_t& next_out) const;
  void collect_changed_inputs(const PortInputs& inputs);
  bool recompute_full(const PortInputs& inputs);
  bool recompute_keys(const PortInputs& inputs);
  void publish(std::vector<std::uint16_t>&& dist, std::vector<std::uint32_t>&& changed, std::uint32_t entries);

  CellId self_;
  std::uint32_t key_count_;
  std::uint16_t max_diameter_;
  VersionCounter* versions_;

  SnapshotPtr current_;
  std::vector<std::uint8_t> next_;
  PortInputs used_;              // the inputs of the last recompute
  bool need_full_ = true;        // state not derived from `used_` (start, corruption)

  // Scratch space reused across recomputes.
  std::vector<std::uint32_t> dirty_keys_;
  std::vector<std::uint8_t> dirty_mark_;
};

}  // namespace afada
