// A cell's routing part: Algorithm 1 (the routing table, rebuilt every round from
// the latest tables its neighbours sent), connection detection by heartbeats
// (§IV-B), suspicion, and the one-key distance to the nearest vacant parking bay
// that rides on the same rounds. docs/routing.md describes it; cells/cell.hpp
// composes it with the reservation and booking parts.
#pragma once

#include <array>
#include <cstdint>

#include "cells/cell_environment.hpp"
#include "cells/connection_detector.hpp"
#include "cells/routing_table.hpp"

namespace afada {

class CellRouting {
 public:
  // `config` and `env` outlive the part (they are the cell's).
  CellRouting(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace);

  // Starts the periodic timers at this cell's next phase-aligned instants and
  // greets the neighbours.
  void start();
  // Algorithm 1: broadcast dist_i (line 2), then rebuild it from the latest tables
  // of the current neighbours (lines 3-8).
  void round();
  // The same Bellman-Ford step as Algorithm 1 for one key, "a vacant bay": 0 at a
  // vacant bay (`vacant_here`), else one more than the best neighbour it may drive
  // to, capped at D (so stale values die out in at most D rounds, as the tables' do).
  void recompute_bay_dist(bool vacant_here);
  void heartbeat_round();
  void timeout_check();
  // Every message: its sender was heard; a routing message's table and bay
  // distance are kept as that port's latest.
  void hear(Direction from, const CellMessage& message);
  void on_physical_connect(Direction port);
  void on_physical_disconnect(Direction port);
  // Evidence that the neighbour at `port` is gone (an unanswered reservation):
  // with suspicion on, it is routed around from now on, until it is heard again.
  void suspect_neighbour(Direction port);
  // Memory corruption: garbage tables, garbage copies of the neighbours' tables, and
  // a detector that believes every plugged-in neighbour is up.
  void corrupt(Rng& rng);
  // Reboot after a crash, keeping the state `what` says.
  void recover(RecoveryState what, Rng& rng);

  const RoutingTable& table() const { return table_; }
  const ConnectionDetector& detector() const { return detector_; }
  // Its distance to the nearest vacant bay, as it will next tell its neighbours.
  std::uint16_t bay_distance() const { return bay_dist_; }
  // A bay just booked says it is no longer vacant at the next round.
  void bay_taken() { bay_dist_ = config_.max_diameter; }
  // What the neighbour at `port` last said: its bay distance (D until heard),
  // whether it sent a table at all, and its distance to `goal` (kNoRoute: none).
  std::uint16_t neighbour_bay_distance(Direction port) const { return latest_bay_[index(port)]; }
  bool has_table_from(Direction port) const { return latest_[index(port)] != nullptr; }
  std::uint16_t neighbour_dist(Direction port, CellId goal) const;

 private:
  CellId id() const { return config_.id; }
  // Algorithm 1, lines 3-8, from the usable ports' latest tables, when they or the
  // ports changed since the last recompute.
  void recompute_if_changed();
  // With suspicion on, a change of the inputs between rounds (a neighbour suspected
  // or heard again, a new table received) is recomputed at once, and a changed
  // table is told to the neighbours at once (a triggered update): a route that went
  // bad is replaced within message delays, not rounds, so no transient loop lasts
  // as long as a move.
  void reroute_now();
  void corrupt_neighbour_copies(Rng& rng);
  DirectionSet ports_where(bool (ConnectionDetector::*is)(Direction) const) const;
  SimTime next_aligned(SimDuration phase, SimDuration period) const;

  // The members every timer and message touches come first, then the table (a
  // recompute on the pipeline's side thread writes it while this thread delivers
  // messages to the cell: apart, they share no cache line).
  CellEnvironment& env_;
  const CellConfig& config_;
  PortInputs latest_{};                                 // the latest table received on each port
  std::array<std::uint16_t, kPortCount> latest_bay_{};  // and the latest bay distance (D until heard)
  std::uint16_t bay_dist_ = 0;
  // Whether a round must recompute: a port's latest table was replaced (or
  // dropped) since the last recompute, or the table was reset; and the ports
  // whose tables that recompute used.
  bool inputs_changed_ = true;
  DirectionSet input_ports_;
  ConnectionDetector detector_;
  TableWorkspace& workspace_;
  alignas(64) RoutingTable table_;
};

}  // namespace afada
