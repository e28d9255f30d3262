// What a cell is given: its configuration (CellConfig), and the world outside it
// (CellEnvironment, implemented by the physical floor, cells/cell_network.hpp, and
// by the fakes of the unit tests).
#pragma once

#include <array>
#include <optional>

#include "cells/cell_messages.hpp"
#include "cells/reservation.hpp"
#include "cells/routing_table.hpp"
#include "core/rng.hpp"
#include "core/sim_time.hpp"

namespace afada {

enum class TimerKind : std::uint8_t { RoutingRound, Heartbeat, HeartbeatTimeout, Reservation };

// What a cell may do to the world outside it; implemented by the physical floor.
class CellEnvironment {
 public:
  virtual ~CellEnvironment() = default;
  virtual SimTime now() const = 0;
  // Sends one message to the neighbours on `ports` (each copy meets its own fate).
  virtual void broadcast(CellId from, DirectionSet ports, CellMessage message) = 0;
  virtual void set_timer(CellId owner, SimTime at, TimerKind kind) = 0;
  // Algorithm 1, lines 3-8: `table` rebuilt from `inputs` (RoutingTable::recompute),
  // now or later, but before anything reads it again (cells/recompute_pipeline.hpp).
  virtual void recompute_table(CellId cell, RoutingTable& table, PortInputs inputs) = 0;
  // Observation hook for monitors (not part of the protocol): dist or next changed.
  virtual void table_changed(CellId cell) = 0;

  // The reservation protocol's view of the world.
  virtual void send_to_vehicle(CellId from, VehicleId to, const Instruction& instruction) = 0;
  // The floor sensor: whether any vehicle body is on the cell now.
  virtual bool floor_covered(CellId cell) const = 0;
  virtual Rng& protocol_rng() = 0;
  virtual ReservationCounters& reservation_counters() = 0;
};

struct CellConfig {
  CellId id;
  // may_route_via[p]: a vehicle may move from this cell to its neighbour at port p,
  // so that neighbour's table is an input of Algorithm 1 (one-way cells, bays).
  std::array<bool, kPortCount> may_route_via{};
  std::uint32_t key_count = 0;
  std::uint16_t max_diameter = 0;         // D of Algorithm 1
  bool is_bay = false;                    // this cell is a parking bay
  bool is_exit = false;                   // vehicles leave the system from this cell
  std::array<bool, kPortCount> bay_at{};  // the neighbour at port p is one
  // The cell wired to port p, if any (a link knows what it is plugged into); the
  // inheritance rule names searched cells by id.
  std::array<std::optional<CellId>, kPortCount> neighbour_at{};
  std::array<bool, kPortCount> exit_at{};  // the neighbour at port p is a way out of the system
  SimDuration routing_period{2'000'000};
  SimDuration routing_phase{0};  // offset of this cell's rounds in [0, period)
  SimDuration heartbeat_period{3'000'000};
  SimDuration heartbeat_phase{0};
  SimDuration heartbeat_timeout{10'000'000};
  // Suspicion (cells/connection_detector.hpp): a neighbour silent this long, or that
  // left a reservation unanswered, is routed around at once; 0: off (the paper's).
  SimDuration suspect_after{0};
  ReservationParams reservation;
};

enum class RecoveryState { Keep, Empty, Corrupt };

}  // namespace afada
