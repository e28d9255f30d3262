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

// Every copy that arrives at the same instant is delivered by one event (with the
// default fixed latency: one event per broadcast), in port order.
void CellNetwork::broadcast(CellId from, DirectionSet ports, const CellMessage& message) {
  const MessageKind kind =
      std::holds_alternative<RoutingMessage>(message) ? MessageKind::RoutingTable : MessageKind::Heartbeat;
  const std::size_t bytes = wire_bytes(message);
  const Position here = map_.position_of(from);
  struct Copy {
    SimDuration latency;
    CellId to;
    Direction port;
    std::uint32_t link_to;
    std::uint32_t run_to;
  };
  std::vector<Copy> copies;
  for (Direction d : kDirections) {
    if (!ports.contains(d)) continue;
    const auto to = neighbour(here, d);
    if (!to) continue;  // nothing plugged in on that side
    const MessageFate fate = channel_.admit(kind, bytes);
    for (int c = 0; c < fate.copies; ++c) {
      copies.push_back({fate.latency[static_cast<std::size_t>(c)], *to, d, link_epoch_[to->value], run_epoch_[to->value]});
    }
  }
  std::stable_sort(copies.begin(), copies.end(), [](const Copy& a, const Copy& b) { return a.latency < b.latency; });
  for (std::size_t i = 0; i < copies.size();) {
    std::size_t j = i;
    while (j < copies.size() && copies[j].latency == copies[i].latency) ++j;
    queue_.schedule_after(copies[i].latency, [this, kind, from, link_from = link_epoch_[from.value], message,
                                              group = std::vector<Copy>(copies.begin() + static_cast<std::ptrdiff_t>(i),
                                                                        copies.begin() + static_cast<std::ptrdiff_t>(j))] {
      for (const Copy& c : group) {
        // The link must still exist and the receiver be the same running cell.
        const bool ok = link_epoch_[from.value] == link_from && link_epoch_[c.to.value] == c.link_to &&
                        run_epoch_[c.to.value] == c.run_to && !crashed_[c.to.value] && cells_[c.to.value];
        if (ok) cells_[c.to.value]->on_message(opposite(c.port), message);
        channel_.record_arrival(kind, ok);
      }
    });
    i = j;
  }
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
