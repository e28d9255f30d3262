#include "cells/cell_network.hpp"

#include <algorithm>

#include "core/topology.hpp"

namespace afada {

std::uint16_t default_max_diameter(int map_diameter) {
  const long d = 2L * map_diameter + 2;
  return static_cast<std::uint16_t>(std::clamp(d, 4L, static_cast<long>(kMaxDiameterLimit)));
}

CellNetwork::CellNetwork(const GridMap& map, const CellNetworkParams& params, EventQueue& queue)
    : map_(map), params_(params),
      max_diameter_(params.max_diameter != 0 ? params.max_diameter : default_max_diameter(Topology(map).diameter())),
      queue_(queue), channel_(queue, params.channel, params.seed),
      state_rng_(params.seed, StreamPurpose::CorruptState),
      cells_(map.slot_count()), crashed_(map.slot_count(), false),
      link_epoch_(map.slot_count(), 0), run_epoch_(map.slot_count(), 0) {}

CellConfig CellNetwork::config_for(Position p) const {
  CellConfig c;
  c.id = map_.id_of(p);
  const CellSpec spec = map_.spec_for_added_cell(p);
  for (Direction d : kDirections) {
    const Position q = step(p, d);
    c.may_route_via[index(d)] = map_.inside(q) && GridMap::move_allowed(spec, map_.spec_for_added_cell(q), d);
  }
  c.key_count = static_cast<std::uint32_t>(map_.slot_count());
  c.max_diameter = max_diameter_;
  c.routing_period = from_seconds(params_.routing_period_s);
  c.heartbeat_period = from_seconds(params_.heartbeat_period_s);
  c.heartbeat_timeout = from_seconds(params_.heartbeat_timeout_s);
  // Each cell's own clock phase, from the seed: cells are not in lock-step.
  Rng phase(params_.seed, StreamPurpose::TimerPhase, c.id.value);
  c.routing_phase = SimDuration(static_cast<std::int64_t>(phase.below(static_cast<std::uint64_t>(c.routing_period.count()))));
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
  cells_[id.value] = std::make_unique<Cell>(config_for(p), *this, versions_);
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

void CellNetwork::add_cell(Position p) {
  plug_in(p);
  cells_[map_.id_of(p).value]->start();
}

void CellNetwork::remove_cell(Position p) {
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
  const CellId id = map_.id_of(p);
  crashed_[id.value] = true;
  ++run_epoch_[id.value];
}

void CellNetwork::recover_cell(Position p) {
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

void CellNetwork::send(CellId from, Direction port, CellMessage message) {
  const auto to = neighbour(map_.position_of(from), port);
  if (!to) return;  // nothing plugged in on that side
  const MessageKind kind =
      std::holds_alternative<RoutingMessage>(message) ? MessageKind::RoutingTable : MessageKind::Heartbeat;
  const std::size_t bytes = wire_bytes(message);
  channel_.send(kind, bytes,
                [this, from, to = *to, port, link_from = link_epoch_[from.value], link_to = link_epoch_[to->value],
                 run_to = run_epoch_[to->value], message = std::move(message)] {
                  // The link must still exist and the receiver be the same running cell.
                  if (link_epoch_[from.value] != link_from || link_epoch_[to.value] != link_to) return false;
                  if (run_epoch_[to.value] != run_to || crashed_[to.value] || !cells_[to.value]) return false;
                  cells_[to.value]->on_message(opposite(port), message);
                  return true;
                });
}

void CellNetwork::set_timer(CellId owner, SimTime at, TimerKind kind, Direction port) {
  queue_.schedule_at(at, [this, owner, kind, port, run = run_epoch_[owner.value]] {
    if (run_epoch_[owner.value] != run || !cells_[owner.value] || crashed_[owner.value]) return;
    cells_[owner.value]->on_timer(kind, port);
  });
}

void CellNetwork::table_changed(CellId cell) {
  ++table_changes_;
  if (observer_) observer_(cell);
}

}  // namespace afada
