#include "cells/cell_network.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "core/input_error.hpp"
#include "core/topology.hpp"

namespace afada {

std::optional<std::string> detection_timing_problem(const CellNetworkParams& p) {
  if (p.heartbeat_timeout_s <= p.heartbeat_period_s) {
    return fmt::format("timeout_s {} must exceed heartbeat_s {}", p.heartbeat_timeout_s, p.heartbeat_period_s);
  }
  const double quiet = std::min(p.routing_period_s, p.heartbeat_period_s);
  if (p.suspect_after_s != 0.0 && (p.suspect_after_s <= quiet || p.suspect_after_s >= p.heartbeat_timeout_s)) {
    return fmt::format(
        "suspect_after_s {} must be 0 (off) or above the shorter of period_s and heartbeat_s ({}: a live "
        "neighbour is that long silent) and below timeout_s {}",
        p.suspect_after_s, quiet, p.heartbeat_timeout_s);
  }
  return std::nullopt;
}

std::uint16_t default_max_diameter(int map_diameter) {
  const long d = 2L * map_diameter + 2;
  return static_cast<std::uint16_t>(std::clamp(d, 4L, static_cast<long>(kMaxDiameterLimit)));
}

std::uint16_t default_max_diameter(const GridMap& map, const std::optional<std::vector<CellId>>& destinations) {
  const Topology topology(map);
  return default_max_diameter(destinations ? topology.longest_route_to(*destinations) : topology.diameter());
}

double routing_memory_estimate(const GridMap& map, std::optional<std::size_t> destinations) {
  constexpr double kTablesPerCell = 4.5;
  const auto cells = static_cast<double>(map.cell_count());
  if (!destinations) {
    return cells * static_cast<double>(map.slot_count()) * static_cast<double>(sizeof(RouteWord)) * kTablesPerCell;
  }
  // The cell, its detector, snapshot headers, timers and messages in flight, which
  // the measured peaks of full tables include: above what the process takes on a
  // 2x2 floor, Berlin_1_256 peaks at 2.9 kB a cell with 8 destinations and 3.5 kB
  // with 64, of which the tables take 81 and 585 bytes
  // (bench/results/routing-destinations.md).
  constexpr double kCellBytes = 4000.0;
  const double words = static_cast<double>(*destinations) + 1.0;
  return cells * (words * static_cast<double>(sizeof(RouteWord)) * kTablesPerCell + kCellBytes);
}

void check_routing_memory(const GridMap& map, const MemoryLimit& limit, const std::string& source, int line,
                          const std::string& what, std::optional<std::size_t> destinations) {
  const double need = routing_memory_estimate(map, destinations);
  if (need <= static_cast<double>(limit.bytes)) return;
  if (destinations) {
    throw InputError(source, line,
                     fmt::format("{}{} cells routing to {} destinations: that takes about {} (every cell keeps "
                                 "tables of {} bytes per destination), more than the limit of {}",
                                 what, map.cell_count(), *destinations, memory_text(need), sizeof(RouteWord),
                                 limit.describe()));
  }
  throw InputError(
      source, line,
      fmt::format("{}{} cells on {} slots: routing them takes about {} (every cell keeps tables of {} "
                  "bytes per slot), more than the limit of {}; routes to only the destinations used need less "
                  "(docs/routing.md, \"Destination-restricted tables\")",
                  what, map.cell_count(), map.slot_count(), memory_text(need), sizeof(RouteWord), limit.describe()));
}

CellNetwork::CellNetwork(const GridMap& map, const CellNetworkParams& params, EventQueue& queue)
    : map_(map),
      params_(params),
      max_diameter_(params.max_diameter != 0 ? params.max_diameter : default_max_diameter(map, params.destinations)),
      queue_(queue),
      channel_(queue, params.channel, params.seed),
      reservation_channel_(queue, params.channel, params.seed, 1),
      vehicle_channel_(queue, params.vehicle_link, params.seed, 2),
      state_rng_(params.seed, StreamPurpose::CorruptState),
      cells_(map.slot_count()),
      crashed_(map.slot_count(), false),
      link_epoch_(map.slot_count(), 0),
      run_epoch_(map.slot_count(), 0),
      covered_(map.slot_count(), 0),
      protocol_rng_(params.seed, StreamPurpose::Reservation) {
  workspace_.use_grid_order(map.width(), map.height());
  if (params.destinations) workspace_.restrict_keys(static_cast<std::uint32_t>(map.slot_count()), *params.destinations);
  if (params.routing_threads == 2) {
    // Help once a 32nd of the floor's rounds (a few hundred microseconds of work on
    // a large floor), between 16 and 256, is queued; hand over from 16 rounds on
    // (some tens of microseconds).
    const std::size_t batch = std::clamp<std::size_t>(map.slot_count() / 32, 16, 256);
    pipeline_ = std::make_unique<RecomputePipeline>(map.slot_count(), batch,
                                                    [this](CellId c, SimTime at) { report_change(c, at); });
  } else if (params.routing_threads != 1) {
    throw std::invalid_argument("CellNetwork: routing_threads must be 1 or 2");
  }
}

CellConfig CellNetwork::config_for(Position p) const {
  CellConfig c;
  c.id = map_.id_of(p);
  const CellSpec spec = map_.spec_for_added_cell(p);
  for (Direction d : kDirections) {
    const Position q = step(p, d);
    c.may_route_via[index(d)] = map_.inside(q) && GridMap::move_allowed(spec, map_.spec_for_added_cell(q), d);
    c.bay_at[index(d)] = map_.inside(q) && map_.spec_for_added_cell(q).kind == CellKind::Bay;
    if (map_.inside(q)) c.neighbour_at[index(d)] = map_.id_of(q);
    c.exit_at[index(d)] = map_.inside(q) && map_.spec_for_added_cell(q).exit;
  }
  c.is_bay = spec.kind == CellKind::Bay;
  c.is_exit = spec.exit;
  c.key_count = workspace_.key_count();
  c.max_diameter = max_diameter_;
  c.routing_period = from_seconds(params_.routing_period_s);
  c.heartbeat_period = from_seconds(params_.heartbeat_period_s);
  c.heartbeat_timeout = from_seconds(params_.heartbeat_timeout_s);
  c.suspect_after = from_seconds(params_.suspect_after_s);
  c.reservation = params_.reservation;
  // Each cell's own clock phase, from the seed: cells are not in lock-step.
  Rng phase(params_.seed, StreamPurpose::TimerPhase, c.id.value);
  c.routing_phase =
      SimDuration(static_cast<std::int64_t>(phase.below(static_cast<std::uint64_t>(c.routing_period.count()))));
  c.heartbeat_phase =
      SimDuration(static_cast<std::int64_t>(phase.below(static_cast<std::uint64_t>(c.heartbeat_period.count()))));
  return c;
}

std::optional<CellId> CellNetwork::neighbour(Position p, Direction d) const {
  const Position q = step(p, d);
  if (!map_.inside(q) || !is_present(map_.id_of(q))) return std::nullopt;
  return map_.id_of(q);
}

void CellNetwork::plug_in(Position p) {
  const CellId id = map_.id_of(p);
  cells_[id.value] = std::make_unique<Cell>(config_for(p), *this, workspace_);
  crashed_[id.value] = false;
  ++link_epoch_[id.value];
  ++run_epoch_[id.value];
  for (Direction d : kDirections) {
    if (auto n = neighbour(p, d)) {
      cells_[id.value]->on_physical_connect(d);
      cells_[n->value]->on_physical_connect(opposite(d));
    }
  }
}

void CellNetwork::boot() {
  for (std::uint32_t v = 0; v < map_.slot_count(); ++v) {
    const Position p = map_.position_of(CellId{v});
    if (map_.has_cell(p)) plug_in(p);
  }
  for (auto& c : cells_) {
    if (!c) continue;
    if (params_.corrupt_start) c->corrupt(state_rng_);
    c->start();
  }
}

// The run-time changes check their preconditions themselves too: two sources of
// changes that disagreed (the failure process and a script, say) would otherwise
// touch a cell that is not there.
void CellNetwork::require(Position p, bool ok, const char* change, const char* expected) const {
  if (!ok) {
    throw std::logic_error(fmt::format("CellNetwork::{}_cell {}: expected {} there", change, to_string(p), expected));
  }
}

void CellNetwork::add_cell(Position p) {
  require(p, map_.inside(p) && !is_present(map_.id_of(p)), "add", "no cell");
  plug_in(p);
  // The slot may have held a cell that promised its floor before it was removed.
  cells_[map_.id_of(p).value]->forget_promises();
  cells_[map_.id_of(p).value]->start();
}

void CellNetwork::remove_cell(Position p) {
  require(p, map_.inside(p) && is_present(map_.id_of(p)), "remove", "a cell");
  const CellId id = map_.id_of(p);
  for (Direction d : kDirections) {
    if (auto n = neighbour(p, d)) cells_[n->value]->on_physical_disconnect(opposite(d));
  }
  cells_[id.value].reset();
  crashed_[id.value] = false;
  ++link_epoch_[id.value];
  ++run_epoch_[id.value];
}

void CellNetwork::crash_cell(Position p) {
  require(p, map_.inside(p) && is_live(map_.id_of(p)), "crash", "a working cell");
  const CellId id = map_.id_of(p);
  crashed_[id.value] = true;
  ++run_epoch_[id.value];
}

void CellNetwork::recover_cell(Position p) {
  require(p, map_.inside(p) && is_present(map_.id_of(p)) && is_crashed(map_.id_of(p)), "recover", "a crashed cell");
  const CellId id = map_.id_of(p);
  crashed_[id.value] = false;
  ++run_epoch_[id.value];
  cells_[id.value]->recover(params_.recovery, state_rng_);
  cells_[id.value]->start();
}

std::vector<bool> CellNetwork::live_mask() const {
  std::vector<bool> live(cells_.size());
  for (std::uint32_t v = 0; v < cells_.size(); ++v) live[v] = is_live(CellId{v});
  return live;
}

namespace {
constexpr std::uint64_t kDeliveryTag = 1ULL << 63U;
}  // namespace

// Every copy that arrives at the same instant is delivered by one event (with the
// default fixed latency: one event per broadcast), in port order.
void CellNetwork::broadcast(CellId from, DirectionSet ports, CellMessage message) {
  const MessageKind kind = message_kind(message);
  Channel& channel = this->*channel_of(kind);
  const std::size_t bytes = wire_bytes(message);
  const Position here = map_.position_of(from);
  struct Timed {
    SimDuration latency;
    Delivery::Copy copy;
  };
  std::array<Timed, 2 * kPortCount> copies{};
  std::size_t n = 0;
  for (Direction d : kDirections) {
    if (!ports.contains(d)) continue;
    const auto to = neighbour(here, d);
    if (!to) continue;  // nothing plugged in on that side
    const MessageFate fate = channel.admit(kind, bytes);
    for (int c = 0; c < fate.copies; ++c) {
      copies[n++] = {fate.latency[static_cast<std::size_t>(c)],
                     {*to, d, link_epoch_[to->value], run_epoch_[to->value]}};
    }
  }
  // By latency, stable (port order among equals): an insertion sort of at most 8.
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i; j > 0 && copies[j].latency < copies[j - 1].latency; --j)
      std::swap(copies[j], copies[j - 1]);
  }
  for (std::size_t i = 0; i < n;) {
    std::size_t slot = 0;
    if (free_deliveries_.empty()) {
      slot = deliveries_.size();
      deliveries_.emplace_back();
    } else {
      slot = free_deliveries_.back();
      free_deliveries_.pop_back();
    }
    Delivery& d = deliveries_[slot];
    d.kind = kind;
    d.from = from;
    d.link_from = link_epoch_[from.value];
    d.count = 0;
    const SimDuration latency = copies[i].latency;
    for (; i < n && copies[i].latency == latency; ++i) d.copies[d.count++] = copies[i].copy;
    // The last delivery takes the message itself (a routing table's count is not touched again).
    if (i == n) {
      d.message = std::move(message);
    } else {
      d.message = message;
    }
    queue_.schedule_at(queue_.now() + latency, *this, kDeliveryTag | slot, 0);
  }
}

void CellNetwork::deliver(std::size_t slot) {
  // Take the delivery out first, so that a handler that sends (and reuses the slab)
  // cannot invalidate it.
  Delivery d = std::move(deliveries_[slot]);
  deliveries_[slot].message = HeartbeatMessage{};
  free_deliveries_.push_back(slot);
  for (std::size_t i = 0; i < d.count; ++i) {
    const Delivery::Copy& c = d.copies[i];
    // The link must still exist and the receiver be the same running cell.
    const bool ok = link_epoch_[d.from.value] == d.link_from && link_epoch_[c.to.value] == c.link_to &&
                    run_epoch_[c.to.value] == c.run_to && !crashed_[c.to.value] && cells_[c.to.value];
    // The reservation protocol reads the table; with suspicion any message may
    // rebuild it (a suspected neighbour heard again).
    if (ok && pipeline_ &&
        ((d.kind != MessageKind::RoutingTable && d.kind != MessageKind::Heartbeat) || params_.suspect_after_s > 0)) {
      pipeline_->settle(c.to);
    }
    if (ok) cells_[c.to.value]->on_message(opposite(c.port), d.message);
    (this->*channel_of(d.kind)).record_arrival(d.kind, ok);
  }
}

void CellNetwork::set_timer(CellId owner, SimTime at, TimerKind kind) {
  queue_.schedule_at(at, *this, owner.value | static_cast<std::uint64_t>(kind) << 32U, run_epoch_[owner.value]);
}

void CellNetwork::fire_timer(std::uint64_t a, std::uint64_t run) {
  const auto owner = static_cast<std::uint32_t>(a & 0xFFFFFFFFU);
  const auto kind = static_cast<TimerKind>((a >> 32U) & 0xFFU);
  // A timer of an earlier life of the cell (before a crash or removal) is void.
  if (run_epoch_[owner] != run || !cells_[owner] || crashed_[owner]) return;
  // A round rebuilds the table, a reservation reads it; heartbeats never look at it.
  // With suspicion, a timeout check may rebuild it too (a neighbour suspected).
  if (pipeline_ && (kind == TimerKind::RoutingRound || kind == TimerKind::Reservation ||
                    (kind == TimerKind::HeartbeatTimeout && params_.suspect_after_s > 0))) {
    pipeline_->settle(CellId{owner});
  }
  cells_[owner]->on_timer(kind);
}

// The cells an event reaches are cold (thousands of cells, each heard from every
// second or so): their hot members (Cell::prefetch) are fetched while the event
// before runs, and a routing message's snapshot, whose count the receivers change.
void CellNetwork::prefetch(std::uint64_t a, std::uint64_t /*b*/) const {
  if ((a & kDeliveryTag) != 0) {
    const Delivery& d = deliveries_[static_cast<std::size_t>(a & ~kDeliveryTag)];
    if (const auto* r = std::get_if<RoutingMessage>(&d.message)) __builtin_prefetch(r->table.get(), 1);
    for (std::size_t i = 0; i < d.count; ++i) {
      if (const Cell* c = cells_[d.copies[i].to.value].get()) c->prefetch();
    }
  } else if (const Cell* c = cells_[a & 0xFFFFFFFFU].get()) {
    c->prefetch();
  }
}

void CellNetwork::on_event(std::uint64_t a, std::uint64_t b) {
  if ((a & kDeliveryTag) != 0) {
    deliver(static_cast<std::size_t>(a & ~kDeliveryTag));
  } else {
    fire_timer(a, b);
  }
}

Channel CellNetwork::*CellNetwork::channel_of(MessageKind k) {
  switch (k) {
    case MessageKind::Heartbeat:
    case MessageKind::RoutingTable: return &CellNetwork::channel_;
    case MessageKind::VehicleAsk:
    case MessageKind::Instruction: return &CellNetwork::vehicle_channel_;
    default: return &CellNetwork::reservation_channel_;
  }
}

const MessageCounts& CellNetwork::counts(MessageKind k) const { return (this->*channel_of(k)).counts(k); }

void CellNetwork::attach_world(World& world) {
  // The world drives the queue itself, and its vehicles read the tables at any time.
  if (pipeline_) throw std::logic_error("CellNetwork: routing_threads 2 is for floors without vehicles");
  world_ = &world;
  world.add_observer(*this);
}

void CellNetwork::attach_vehicle(VehicleId v, VehicleEndpoint& endpoint, std::optional<Position> entry) {
  if (vehicles_.size() <= v.value) vehicles_.resize(v.value + 1);
  vehicles_[v.value] = {&endpoint, entry};
}

void CellNetwork::set_entry(VehicleId v, Position entry) { vehicles_.at(v.value).entry = entry; }

// The vehicle link reaches the cell the vehicle stands on; a vehicle outside
// reaches its entry cell; a moving vehicle reaches none.
void CellNetwork::send_from_vehicle(VehicleId v, const VehicleAsk& ask) {
  std::optional<Position> at;
  if (const auto pose = world_ ? world_->pose(v) : std::nullopt) {
    if (!pose->moving()) at = pose->at;
  } else if (v.value < vehicles_.size()) {
    at = vehicles_[v.value].entry;
  }
  const MessageFate fate = vehicle_channel_.admit(MessageKind::VehicleAsk, wire_bytes(ask));
  for (int c = 0; c < fate.copies; ++c) {
    if (!at || !map_.inside(*at)) {
      vehicle_channel_.record_arrival(MessageKind::VehicleAsk, false);
      continue;
    }
    const CellId to = map_.id_of(*at);
    const std::uint32_t run = run_epoch_[to.value];
    queue_.schedule_at(queue_.now() + fate.latency[static_cast<std::size_t>(c)], [this, to, run, ask] {
      const bool ok = run_epoch_[to.value] == run && is_live(to);
      vehicle_channel_.record_arrival(MessageKind::VehicleAsk, ok);
      if (ok) cells_[to.value]->on_vehicle(ask);
    });
  }
}

void CellNetwork::send_to_vehicle(CellId from, VehicleId to, const Instruction& instruction) {
  const MessageFate fate = vehicle_channel_.admit(MessageKind::Instruction, wire_bytes(instruction));
  const Position here = map_.position_of(from);
  for (int c = 0; c < fate.copies; ++c) {
    queue_.schedule_at(queue_.now() + fate.latency[static_cast<std::size_t>(c)], [this, here, to, instruction] {
      bool ok = false;
      if (to.value < vehicles_.size() && vehicles_[to.value].endpoint != nullptr) {
        const auto pose = world_ ? world_->pose(to) : std::nullopt;
        ok = pose ? !pose->moving() && pose->at == here : vehicles_[to.value].entry == here;
      }
      vehicle_channel_.record_arrival(MessageKind::Instruction, ok);
      if (ok) vehicles_[to.value].endpoint->on_instruction(instruction);
    });
  }
}

void CellNetwork::floor_change(Position p, int delta) {
  if (!map_.inside(p)) return;
  const CellId id = map_.id_of(p);
  covered_[id.value] += delta;
  if (is_live(id)) cells_[id.value]->on_floor_changed();
}

void CellNetwork::on_enter(VehicleId /*v*/, Position at) { floor_change(at, +1); }
void CellNetwork::on_depart(VehicleId /*v*/, Position /*from*/, Position to) { floor_change(to, +1); }
void CellNetwork::on_arrive(VehicleId /*v*/, Position from, Position /*at*/) { floor_change(from, -1); }
void CellNetwork::on_leave(VehicleId /*v*/, Position at) { floor_change(at, -1); }

void CellNetwork::table_changed(CellId cell) { report_change(cell, queue_.now()); }

void CellNetwork::report_change(CellId cell, SimTime at) {
  ++table_changes_;
  if (observer_) observer_(cell, at);
}

void CellNetwork::recompute_table(CellId cell, RoutingTable& table, PortInputs inputs) {
  if (pipeline_ && in_run_until_) {
    pipeline_->submit(cell, table, std::move(inputs), queue_.now());
  } else if (table.recompute(inputs)) {
    table_changed(cell);
  }
}

// The cells' own events (timers, deliveries) run in batches beside the recomputes
// of the batch before; anything else (a scripted change, a check) runs with every
// table settled.
void CellNetwork::run_until(SimTime until) {
  if (!pipeline_) {
    queue_.run_until(until);
    return;
  }
  in_run_until_ = true;
  const auto ours = [&] { return queue_.next_handler() == this && queue_.next_time(SimTime::max()) <= until; };
  try {
    for (;;) {
      bool full = false;
      pipeline_->step([&] {
        while (ours()) {
          if (pipeline_->should_hand_over()) {
            full = true;
            return;
          }
          queue_.run_next();
        }
      });
      if (full) continue;
      pipeline_->drain();
      if (queue_.next_time(SimTime::max()) > until) break;
      queue_.run_next();  // not the cells': every table is settled and reported
    }
  } catch (...) {
    in_run_until_ = false;
    try {
      pipeline_->drain();  // the tables as far as the run got, every change reported
    } catch (...) {        // the first failure is the one to tell
    }
    throw;
  }
  in_run_until_ = false;
  queue_.run_until(until);
}

std::uint64_t CellNetwork::recomputes_beside() const { return pipeline_ ? pipeline_->side_jobs() : 0; }
std::uint64_t CellNetwork::recomputes_here() const { return pipeline_ ? pipeline_->here_jobs() : 0; }

}  // namespace afada
