// One routing experiment: boot the cells of a map, apply scripted topology changes,
// and measure, for the start and every change, the simulated time until all tables
// equal ground truth (the routing checker), plus message counts.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cells/cell_network.hpp"
#include "core/event_queue.hpp"
#include "core/topology.hpp"
#include "monitors/convergence_tracker.hpp"
#include "sim/scripted_event.hpp"

namespace afada {

struct RoutingRunConfig {
  CellNetworkParams network;
  std::vector<ScriptedEvent> events;  // validated (validate_events)
  // Stop time; none = stop once the tables have been correct for a heartbeat timeout
  // and two rounds after the last event, or at auto_until_cap_s() if they never are.
  std::optional<double> until_s;
};

// The config with its defaults filled in from the map (D when 0: from the map's
// diameter, or with restricted destinations from the longest route to one).
RoutingRunConfig with_defaults(RoutingRunConfig config, const MapStats& stats, const GridMap& map);

// `count` distinct cells of the map drawn uniformly from `seed`, by increasing id:
// destinations for restricted tables (CellNetworkParams::destinations).
std::vector<CellId> random_destinations(const GridMap& map, std::size_t count, std::uint64_t seed);

struct EventOutcome {
  std::string kind;              // "start", "add", "remove", "crash", "recover"
  std::optional<Position> cell;  // none for "start"
  double t_s = 0.0;
  std::size_t live_cells = 0;                     // after the change
  int live_diameter = 0;                          // of the live move graph after the change
  std::optional<double> converged_after_s;        // none: not converged before the next change / the end
  std::optional<double> first_converged_after_s;  // first time all tables were correct
  std::uint64_t relapses = 0;                     // times they went wrong again before the next change
  double wrong_after_first_s = 0.0;               // time spent wrong after first_converged
};

class RoutingRun {
 public:
  // `stats` are the map's own figures (Topology(map).stats(); the diameter is
  // not needed with restricted destinations).
  RoutingRun(const GridMap& map, const MapStats& stats, RoutingRunConfig config);

  // `progress(now_s, horizon_s)` is called about once per simulated routing period.
  void run(const std::function<void(double, double)>& progress = {});

  const GridMap& map() const { return map_; }
  const MapStats& map_stats() const { return stats_; }
  const RoutingRunConfig& config() const { return config_; }
  const CellNetwork& network() const { return network_; }
  const ConvergenceTracker& tracker() const { return tracker_; }
  const std::vector<EventOutcome>& outcomes() const { return outcomes_; }
  double end_time_s() const { return to_seconds(queue_.now()); }
  std::uint64_t events_executed() const { return queue_.executed(); }
  // The hard stop of an automatic run.
  double auto_until_cap_s() const;

 private:
  void apply_group(std::size_t first, std::size_t last);
  EventOutcome outcome_now(std::string kind, std::optional<Position> cell, double t_s) const;
  void close_window();
  bool settled() const;

  const GridMap& map_;
  MapStats stats_;
  RoutingRunConfig config_;
  EventQueue queue_;
  CellNetwork network_;
  ConvergenceTracker tracker_;
  std::vector<EventOutcome> outcomes_;
  std::size_t window_start_ = 0;  // first outcome of the current window
};

}  // namespace afada
