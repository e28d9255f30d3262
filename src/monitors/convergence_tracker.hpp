// Watches a CellNetwork and tells when every live cell's tables equal ground truth
// (RoutingChecker): when a cell publishes a table that lists its changes, only the
// changed entries are re-checked; any other table, and every cell when the live
// graph changes, is checked whole. Convergence time = the last instant the number
// of wrong cells dropped to zero.
#pragma once

#include <optional>
#include <vector>

#include "cells/cell_network.hpp"
#include "monitors/routing_checker.hpp"

namespace afada {

class ConvergenceTracker {
 public:
  explicit ConvergenceTracker(const CellNetwork& network);

  // The live graph changed (boot, add, remove, crash, recover).
  void topology_changed();
  // `cell` published a new table at `at` (CellNetwork::set_table_observer).
  void table_changed(CellId cell, SimTime at);

  // Since the last topology change: when the tables were first all correct, how
  // often they went wrong again (lost heartbeats can drop a live neighbour), and
  // for how long in all.
  struct Window {
    SimTime start{0};
    std::optional<SimTime> first_converged;
    std::uint64_t relapses = 0;
    SimDuration wrong_after_first{0};
  };
  // The current window, with the time wrong so far counted up to now.
  Window window() const;

  bool converged() const { return wrong_count_ == 0; }
  std::size_t wrong_cells() const { return wrong_count_; }
  // When the tables last became all correct, if they are now.
  std::optional<SimTime> converged_since() const { return converged() ? converged_since_ : std::nullopt; }
  const RoutingChecker& checker() const { return checker_; }
  // The first wrong cell's problem, for diagnostics.
  std::optional<std::string> first_error() const;

 private:
  void recheck(CellId cell, SimTime now);
  void set_wrong(CellId cell, bool wrong, SimTime now);

  const CellNetwork& network_;
  RoutingChecker checker_;
  std::vector<bool> wrong_;
  std::vector<std::uint32_t> wrong_entries_;  // per cell, valid while its table is followed
  std::vector<std::uint64_t> seen_version_;   // the published table last checked, per cell
  std::size_t wrong_count_ = 0;
  std::optional<SimTime> converged_since_;
  Window window_;
  SimTime wrong_since_{0};
};

}  // namespace afada
