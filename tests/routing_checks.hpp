// Checks of a routing run's tables shared by the routing tests.
#pragma once

#include <cstdint>
#include <vector>

#include "cells/cell_network.hpp"
#include "core/event_queue.hpp"
#include "core/sim_time.hpp"
#include "monitors/convergence_tracker.hpp"
#include "monitors/routing_checker.hpp"

namespace afada::testing {

// Wrong live cells by a fresh checker looking at whole tables (not the tracker's
// incremental bookkeeping), over the network's keys (all cells, or its destinations).
inline std::size_t wrong_cells_by_full_check(const CellNetwork& net) {
  RoutingChecker fresh(net.map(), net.max_diameter(), net.params().destinations);
  fresh.set_live_cells(net.live_mask());
  std::size_t wrong = 0;
  std::vector<std::uint16_t> dist;
  std::vector<std::uint8_t> next;
  for (std::uint32_t v = 0; v < net.map().slot_count(); ++v) {
    if (!net.is_live(CellId{v})) continue;
    net.cell(CellId{v})->routing().export_tables(dist, next);
    wrong += fresh.find_error(CellId{v}, dist, next).has_value();
  }
  return wrong;
}

// A floor of cells alone, with its convergence tracker, for timing questions.
struct Floor {
  explicit Floor(const GridMap& m, CellNetworkParams p = {}) : map(m), net(map, p, queue), tracker(net) {
    net.set_table_observer([this](CellId c, SimTime at) { tracker.table_changed(c, at); });
    net.boot();
    tracker.topology_changed();
  }
  void run_to(double t_s) { queue.run_until(from_seconds(t_s)); }
  const ConnectionDetector& detector(Position p) const { return net.cell(map.id_of(p))->connections(); }
  GridMap map;
  EventQueue queue;
  CellNetwork net;
  ConvergenceTracker tracker;
};

}  // namespace afada::testing
