#include "cells/cell.hpp"

namespace afada {

namespace {
constexpr std::size_t kHeaderBytes = 8;
constexpr std::size_t kEntryBytes = 6;
}  // namespace

MessageKind message_kind(const CellMessage& m) {
  switch (m.index()) {
    case 0: return MessageKind::Heartbeat;
    case 1: return MessageKind::RoutingTable;
    case 2: return MessageKind::ReserveRequest;
    case 3: return MessageKind::ReserveReply;
    case 4: return MessageKind::Release;
    case 5: return MessageKind::BookRequest;
    case 6: return MessageKind::BookReply;
    default: return MessageKind::BayFreed;
  }
}

namespace {
// The inheritance rule's fields: a rank (level, since, id) and a count and list of
// searched cells; a reply's refusal reason only when it is not a plain one.
constexpr std::size_t kRankBytes = 1 + 8 + 4;
std::size_t searched_bytes(const std::vector<CellId>& s) { return 2 + 4 * s.size(); }
}  // namespace

std::size_t wire_bytes(const CellMessage& m) {
  if (const auto* r = std::get_if<RoutingMessage>(&m)) return kHeaderBytes + kEntryBytes * r->table->present;
  if (const auto* q = std::get_if<ReserveRequest>(&m)) {
    const std::size_t base = kHeaderBytes + 4 + 4 + 4 + 1 + 1 + 4;  // vehicle, seq, goal, depth, horizon, budget
    return q->priority ? base + kRankBytes + searched_bytes(q->searched) : base;
  }
  if (const auto* a = std::get_if<ReserveReply>(&m)) {
    const std::size_t base = kHeaderBytes + 4 + 4 + 1 + 4 + 1;  // ..., blocker, parked
    const bool reason = a->refusal != ReserveReply::Refusal::Busy || !a->searched.empty();
    return reason ? base + 1 + searched_bytes(a->searched) : base;
  }
  if (const auto* b = std::get_if<BookRequest>(&m)) return kHeaderBytes + 4 + 4 + 1 + b->back.size();
  if (const auto* b = std::get_if<BookReply>(&m)) return kHeaderBytes + 4 + 4 + 4 + 1 + b->back.size();
  if (std::holds_alternative<BayFreed>(m)) return kHeaderBytes + 4 + 2;
  switch (message_kind(m)) {
    case MessageKind::Release: return kHeaderBytes + 4;
    default: return kHeaderBytes;
  }
}

std::size_t wire_bytes(const VehicleAsk& m) {
  return kHeaderBytes + 4 + 4 + 4 * m.goals.size() + 4 + 1 + (m.priority ? kRankBytes : 0) + (m.bay ? 4 : 0);
}
std::size_t wire_bytes(const Instruction& m) { return kHeaderBytes + 1 + 4 + 1 + 4 + 1 + 4 + 1 + (m.bay ? 4 : 0); }

Cell::Cell(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace)
    : env_(env),
      bay_dist_(config.max_diameter),
      detector_(config.heartbeat_timeout, config.suspect_after),
      config_(config),
      workspace_(workspace),
      table_(config.id, config.key_count, config.max_diameter, workspace) {
  latest_bay_.fill(config.max_diameter);
}

SimTime Cell::next_aligned(SimDuration phase, SimDuration period) const {
  const SimTime now = env_.now();
  if (now <= phase) return phase;
  const auto k = (now - phase + period - SimDuration{1}) / period;
  return phase + k * period;
}

void Cell::start() {
  env_.set_timer(id(), next_aligned(config_.routing_phase, config_.routing_period), TimerKind::RoutingRound);
  env_.set_timer(id(), next_aligned(config_.heartbeat_phase, config_.heartbeat_period), TimerKind::Heartbeat);
  // A freshly (re)started cell greets its neighbours at once (physical detection
  // told it they are there; the greeting lets them hear it).
  heartbeat_round();
}

void Cell::on_timer(TimerKind kind) {
  switch (kind) {
    case TimerKind::RoutingRound:
      routing_round();
      env_.set_timer(id(), env_.now() + config_.routing_period, TimerKind::RoutingRound);
      break;
    case TimerKind::Heartbeat:
      heartbeat_round();
      env_.set_timer(id(), env_.now() + config_.heartbeat_period, TimerKind::Heartbeat);
      break;
    case TimerKind::HeartbeatTimeout: timeout_check(); break;
    case TimerKind::Reservation:
      armed_at_ = SimTime::max();
      reservation_check();
      break;
  }
}

// Algorithm 1: broadcast dist_i (line 2), then rebuild it from the latest tables of
// the current neighbours (lines 3-8).
void Cell::routing_round() {
  const DirectionSet up = ports_where(&ConnectionDetector::is_up);
  if (!up.empty()) env_.broadcast(id(), up, RoutingMessage{table_.published(), bay_dist_});
  recompute_if_changed();
  recompute_bay_dist();
}

void Cell::recompute_if_changed() {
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

void Cell::suspect_neighbour(Direction port) {
  if (detector_.suspect(port)) reroute_now();
}

void Cell::reroute_now() {
  const SnapshotPtr before = table_.published();
  recompute_if_changed();
  if (table_.published() == before) return;
  const DirectionSet up = ports_where(&ConnectionDetector::is_up);
  if (!up.empty()) env_.broadcast(id(), up, RoutingMessage{table_.published(), bay_dist_});
}

bool Cell::vacant_bay() const {
  const SimTime now = env_.now();
  return config_.is_bay && !hold_ && !env_.floor_covered(id()) && !(booked_for_ && now < booked_for_->until) &&
         now >= unlet_until_;
}

// The same Bellman-Ford step as Algorithm 1 for one key, "a vacant bay": 0 at a
// vacant bay, else one more than the best neighbour it may drive to, capped at D
// (so stale values die out in at most D rounds, as the tables' do).
void Cell::recompute_bay_dist() {
  const std::uint16_t none = config_.max_diameter;
  if (config_.is_bay) {
    bay_dist_ = vacant_bay() ? 0 : none;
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

void Cell::heartbeat_round() {
  const DirectionSet plugged = ports_where(&ConnectionDetector::is_physical);
  if (!plugged.empty()) env_.broadcast(id(), plugged, HeartbeatMessage{});
}

DirectionSet Cell::ports_where(bool (ConnectionDetector::*is)(Direction) const) const {
  DirectionSet s;
  for (Direction p : kDirections) {
    if ((detector_.*is)(p)) s.insert(p);
  }
  return s;
}

void Cell::timeout_check() {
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

void Cell::on_message(Direction from, const CellMessage& message) {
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
  if (const auto* q = std::get_if<ReserveRequest>(&message)) {
    on_reserve_request(from, *q);
  } else if (const auto* a = std::get_if<ReserveReply>(&message)) {
    on_reserve_reply(from, *a);
  } else if (const auto* l = std::get_if<ReleaseMessage>(&message)) {
    on_release(*l);
  } else if (const auto* b = std::get_if<BookRequest>(&message)) {
    on_book_request(from, *b);
  } else if (const auto* k = std::get_if<BookReply>(&message)) {
    on_book_reply(*k);
  } else if (const auto* f = std::get_if<BayFreed>(&message)) {
    on_bay_freed(*f);
  }
}

void Cell::on_physical_connect(Direction port) {
  detector_.physical_connect(port);
  latest_[index(port)] = nullptr;
  inputs_changed_ = true;
}

void Cell::on_physical_disconnect(Direction port) {
  detector_.physical_disconnect(port);
  latest_[index(port)] = nullptr;
  inputs_changed_ = true;
}

void Cell::corrupt(Rng& rng) {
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

void Cell::corrupt_neighbour_copies(Rng& rng) {
  for (Direction p : kDirections) {
    latest_[index(p)] = detector_.is_physical(p)
                            ? RoutingTable::garbage_snapshot(config_.key_count, config_.max_diameter, workspace_, rng)
                            : nullptr;
  }
  inputs_changed_ = true;
}

void Cell::recover(RecoveryState what, Rng& rng) {
  // The detector reboots in every mode: ports are down until heard (a garbage
  // belief in live ports would need a timeout check of its own).
  detector_.restart();
  forget_promises();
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
