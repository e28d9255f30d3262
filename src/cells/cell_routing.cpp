#include "cells/cell_routing.hpp"

#include <algorithm>

namespace afada {

CellRouting::CellRouting(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace)
    : env_(env),
      config_(config),
      bay_dist_(config.max_diameter),
      detector_(config.heartbeat_timeout, config.suspect_after),
      workspace_(workspace),
      table_(config.id, config.key_count, config.max_diameter, workspace) {
  latest_bay_.fill(config.max_diameter);
}

SimTime CellRouting::next_aligned(SimDuration phase, SimDuration period) const {
  const SimTime now = env_.now();
  if (now <= phase) return phase;
  const auto k = (now - phase + period - SimDuration{1}) / period;
  return phase + k * period;
}

void CellRouting::start() {
  env_.set_timer(id(), next_aligned(config_.routing_phase, config_.routing_period), TimerKind::RoutingRound);
  env_.set_timer(id(), next_aligned(config_.heartbeat_phase, config_.heartbeat_period), TimerKind::Heartbeat);
  // A freshly (re)started cell greets its neighbours at once (physical detection
  // told it they are there; the greeting lets them hear it).
  heartbeat_round();
}

void CellRouting::round() {
  const DirectionSet up = ports_where(&ConnectionDetector::is_up);
  if (!up.empty()) env_.broadcast(id(), up, RoutingMessage{table_.published(), bay_dist_});
  recompute_if_changed();
}

void CellRouting::recompute_if_changed() {
  DirectionSet ports;  // the ports whose latest table is an input (up, and not suspected)
  for (Direction p : kDirections) {
    if (detector_.is_usable(p) && config_.may_route_via[index(p)] && latest_[index(p)]) ports.insert(p);
  }
  // The same tables as last round give the same table (the common case once
  // converged): nothing to copy, nothing to recompute, and nothing of the table
  // read but the snapshot just broadcast (the side thread may have written the
  // table last).
  if (inputs_changed_ || ports != input_ports_) {
    PortInputs inputs{};
    for (Direction p : kDirections) {
      if (ports.contains(p)) inputs[index(p)] = latest_[index(p)];
    }
    env_.recompute_table(id(), table_, std::move(inputs));
    inputs_changed_ = false;
    input_ports_ = ports;
  }
}

void CellRouting::suspect_neighbour(Direction port) {
  if (detector_.suspect(port)) reroute_now();
}

void CellRouting::reroute_now() {
  const SnapshotPtr before = table_.published();
  recompute_if_changed();
  if (table_.published() == before) return;
  const DirectionSet up = ports_where(&ConnectionDetector::is_up);
  if (!up.empty()) env_.broadcast(id(), up, RoutingMessage{table_.published(), bay_dist_});
}

void CellRouting::recompute_bay_dist(bool vacant_here) {
  const std::uint16_t none = config_.max_diameter;
  if (config_.is_bay) {
    bay_dist_ = vacant_here ? 0 : none;
    return;
  }
  std::uint16_t best = none;
  for (Direction p : kDirections) {
    if (!detector_.is_up(p) || !config_.may_route_via[index(p)]) continue;
    const std::uint16_t d = latest_bay_[index(p)];
    if (d + 1 < best) best = static_cast<std::uint16_t>(d + 1);
  }
  bay_dist_ = best;
}

std::uint16_t CellRouting::neighbour_dist(Direction port, CellId goal) const {
  const SnapshotPtr& t = latest_[index(port)];
  if (!t) return kNoRoute;
  return word_dist(t->words[workspace_.slot_of(goal.value)]);
}

void CellRouting::hear(Direction from, const CellMessage& message) {
  const ConnectionDetector::Heard h = detector_.heard(from, env_.now());
  if (h.check_at) env_.set_timer(id(), *h.check_at, TimerKind::HeartbeatTimeout);
  if (const auto* r = std::get_if<RoutingMessage>(&message)) {
    if (detector_.is_up(from)) {
      if (latest_[index(from)] != r->table) {  // an unchanged table: no count to touch
        latest_[index(from)] = r->table;
        inputs_changed_ = true;
      }
      latest_bay_[index(from)] = std::min(r->bay_dist, config_.max_diameter);
    }
  }
  // Suspicion: a suspected neighbour that speaks again is routed through at once,
  // and a new table is used at once.
  if (h.cleared || (detector_.suspicion_on() && inputs_changed_)) reroute_now();
}

void CellRouting::heartbeat_round() {
  const DirectionSet plugged = ports_where(&ConnectionDetector::is_physical);
  if (!plugged.empty()) env_.broadcast(id(), plugged, HeartbeatMessage{});
}

DirectionSet CellRouting::ports_where(bool (ConnectionDetector::*is)(Direction) const) const {
  DirectionSet s;
  for (Direction p : kDirections) {
    if ((detector_.*is)(p)) s.insert(p);
  }
  return s;
}

void CellRouting::timeout_check() {
  const ConnectionDetector::Checked c = detector_.check(env_.now());
  // A neighbour that is no longer current contributes nothing until it is heard
  // again and sends a fresh table.
  for (Direction d : kDirections) {
    if (c.went_down.contains(d)) {
      latest_[index(d)] = nullptr;
      latest_bay_[index(d)] = config_.max_diameter;
      inputs_changed_ = true;
    }
  }
  if (c.check_at) env_.set_timer(id(), *c.check_at, TimerKind::HeartbeatTimeout);
  // Suspicion: a neighbour silent for a while is routed around at once.
  if (!c.suspected.empty() || (detector_.suspicion_on() && !c.went_down.empty())) reroute_now();
}

void CellRouting::on_physical_connect(Direction port) {
  detector_.physical_connect(port);
  latest_[index(port)] = nullptr;
  inputs_changed_ = true;
}

void CellRouting::on_physical_disconnect(Direction port) {
  detector_.physical_disconnect(port);
  latest_[index(port)] = nullptr;
  inputs_changed_ = true;
}

void CellRouting::corrupt(Rng& rng) {
  table_.corrupt(rng);
  corrupt_neighbour_copies(rng);  // and inputs_changed_: the table must be rebuilt
  // The belief "up" must be confirmed by a heartbeat within the timeout, like any.
  env_.set_timer(id(), detector_.assume_up(env_.now()), TimerKind::HeartbeatTimeout);
  if (detector_.suspicion_on()) {  // and a garbage belief in which neighbours are gone
    DirectionSet s;
    for (Direction d : kDirections) {
      if (rng.bernoulli(0.5)) s.insert(d);
    }
    detector_.assume_suspected(s);
  }
  env_.table_changed(id());
}

void CellRouting::corrupt_neighbour_copies(Rng& rng) {
  for (Direction p : kDirections) {
    latest_[index(p)] = detector_.is_physical(p)
                            ? RoutingTable::garbage_snapshot(config_.key_count, config_.max_diameter, workspace_, rng)
                            : nullptr;
  }
  inputs_changed_ = true;
}

void CellRouting::recover(RecoveryState what, Rng& rng) {
  // The detector reboots in every mode: ports are down until heard (a garbage
  // belief in live ports would need a timeout check of its own).
  detector_.restart();
  latest_bay_.fill(config_.max_diameter);
  inputs_changed_ = true;  // in every mode: the tables received are gone or garbage
  switch (what) {
    case RecoveryState::Keep:  // its own dist and next survive; the neighbours' are stale
      latest_ = {};
      break;
    case RecoveryState::Empty:
      table_.reset_empty();
      latest_ = {};
      bay_dist_ = config_.max_diameter;
      break;
    case RecoveryState::Corrupt:
      table_.corrupt(rng);
      corrupt_neighbour_copies(rng);
      break;
  }
  env_.table_changed(id());
}

}  // namespace afada
