#include "sim/routing_run.hpp"

#include <algorithm>

#include "core/rng.hpp"

namespace afada {

RoutingRunConfig with_defaults(RoutingRunConfig config, const MapStats& stats, const GridMap& map) {
  auto& n = config.network;
  if (n.max_diameter == 0) {
    n.max_diameter = n.destinations ? default_max_diameter(map, n.destinations) : default_max_diameter(stats.diameter);
  }
  return config;
}

std::vector<CellId> random_destinations(const GridMap& map, std::size_t count, std::uint64_t seed) {
  std::vector<CellId> cells;
  for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
    if (map.has_cell(map.position_of(CellId{v}))) cells.push_back(CellId{v});
  }
  count = std::min(count, cells.size());
  Rng rng(seed, StreamPurpose::Destinations);
  for (std::size_t i = 0; i < count; ++i) {  // a partial Fisher-Yates shuffle
    std::swap(cells[i], cells[i + rng.below(cells.size() - i)]);
  }
  cells.resize(count);
  std::sort(cells.begin(), cells.end(), [](CellId a, CellId b) { return a.value < b.value; });
  return cells;
}

RoutingRun::RoutingRun(const GridMap& map, const MapStats& stats, RoutingRunConfig config)
    : map_(map),
      stats_(stats),
      config_(with_defaults(std::move(config), stats, map)),
      network_(map_, config_.network, queue_),
      tracker_(network_) {
  network_.set_table_observer([this](CellId c, SimTime at) { tracker_.table_changed(c, at); });
}

double RoutingRun::auto_until_cap_s() const {
  const double last = config_.events.empty() ? 0.0 : config_.events.back().t_s;
  const auto& p = config_.network;
  // Stale entries grow by about one every two rounds until they reach D (bench/results/
  // measurements.md, "Measured"); a lost table delays a hop by a round, and a hop never takes less
  // than the latency. Twice that, plus slack (loss counted at most as 0.9).
  const double rounds = (4.0 * network_.max_diameter() + 20.0) / (1.0 - std::min(p.channel.loss, 0.9));
  const double round_s = p.routing_period_s + p.channel.latency_s + p.channel.latency_jitter_s;
  return last + p.heartbeat_timeout_s + rounds * round_s;
}

// Records the convergence time of the window that is ending, for all its outcomes.
void RoutingRun::close_window() {
  const double t0 = outcomes_[window_start_].t_s;
  std::optional<double> after;
  if (auto since = tracker_.converged_since()) after = to_seconds(*since) - t0;
  const ConvergenceTracker::Window w = tracker_.window();
  for (std::size_t i = window_start_; i < outcomes_.size(); ++i) {
    EventOutcome& o = outcomes_[i];
    o.converged_after_s = after;
    if (w.first_converged) o.first_converged_after_s = to_seconds(*w.first_converged) - t0;
    o.relapses = w.relapses;
    o.wrong_after_first_s = to_seconds(w.wrong_after_first);
  }
}

EventOutcome RoutingRun::outcome_now(std::string kind, std::optional<Position> cell, double t_s) const {
  EventOutcome o;
  o.kind = std::move(kind);
  o.cell = cell;
  o.t_s = t_s;
  o.live_cells = tracker_.checker().live_cells().size();
  o.live_diameter = tracker_.checker().live_diameter();
  return o;
}

void RoutingRun::apply_group(std::size_t first, std::size_t last) {
  close_window();
  window_start_ = outcomes_.size();
  for (std::size_t i = first; i < last; ++i) {
    const ScriptedEvent& e = config_.events[i];
    switch (e.kind) {
      case ScriptedEvent::Kind::Add: network_.add_cell(e.cell); break;
      case ScriptedEvent::Kind::Remove: network_.remove_cell(e.cell); break;
      case ScriptedEvent::Kind::Crash: network_.crash_cell(e.cell); break;
      case ScriptedEvent::Kind::Recover: network_.recover_cell(e.cell); break;
    }
  }
  tracker_.topology_changed();
  for (std::size_t i = first; i < last; ++i) {
    const ScriptedEvent& e = config_.events[i];
    outcomes_.push_back(outcome_now(std::string(kind_name(e.kind)), e.cell, e.t_s));
  }
}

bool RoutingRun::settled() const {
  const auto since = tracker_.converged_since();
  if (!since) return false;
  // Correct for one heartbeat timeout and two rounds: a neighbour wrongly dropped
  // for lost heartbeats shows within the timeout.
  const auto& p = config_.network;
  const double margin =
      p.heartbeat_timeout_s + 2.0 * p.routing_period_s + p.channel.latency_s + p.channel.latency_jitter_s;
  return to_seconds(queue_.now() - *since) >= margin;
}

void RoutingRun::run(const std::function<void(double, double)>& progress) {
  network_.boot();
  tracker_.topology_changed();
  outcomes_.push_back(outcome_now("start", std::nullopt, 0.0));
  // Events at one instant form one group: one change of the live graph.
  const auto& ev = config_.events;
  for (std::size_t i = 0; i < ev.size();) {
    std::size_t j = i;
    while (j < ev.size() && ev[j].t_s == ev[i].t_s) ++j;
    queue_.schedule_at(from_seconds(ev[i].t_s), [this, i, j] { apply_group(i, j); });
    i = j;
  }
  const double last_event = ev.empty() ? 0.0 : ev.back().t_s;
  const double horizon = config_.until_s.value_or(auto_until_cap_s());
  const SimDuration chunk = from_seconds(config_.network.routing_period_s);
  while (queue_.now() < from_seconds(horizon)) {
    network_.run_until(std::min(queue_.now() + chunk, from_seconds(horizon)));
    if (progress) progress(end_time_s(), horizon);
    if (!config_.until_s && end_time_s() >= last_event && settled()) break;
  }
  close_window();
}

}  // namespace afada
