// A cell agent: a computing unit that sees only its own state and the messages of
// its four adjacent cells. It runs Algorithm 1 (routing) and connection detection
// on its own timers, out of phase with every other cell.
#pragma once

#include <array>
#include <variant>

#include "cells/connection_detector.hpp"
#include "cells/routing_table.hpp"
#include "core/sim_time.hpp"

namespace afada {

struct HeartbeatMessage {};
struct RoutingMessage {
  SnapshotPtr table;  // dist_j at the time of the broadcast
};
using CellMessage = std::variant<HeartbeatMessage, RoutingMessage>;

// Wire size of a message, for byte counts: an 8-byte header (kind, sender id,
// length), then 6 bytes per routing entry (4-byte id, 2-byte distance).
std::size_t wire_bytes(const CellMessage& m);

enum class TimerKind : std::uint8_t { RoutingRound, Heartbeat, HeartbeatTimeout };

// What a cell may do to the world outside it; implemented by the physical floor.
class CellEnvironment {
 public:
  virtual ~CellEnvironment() = default;
  virtual SimTime now() const = 0;
  // Sends one message to the neighbours on `ports` (each copy meets its own fate).
  virtual void broadcast(CellId from, DirectionSet ports, const CellMessage& message) = 0;
  virtual void set_timer(CellId owner, SimTime at, TimerKind kind) = 0;
  // Observation hook for monitors (not part of the protocol): dist or next changed.
  virtual void table_changed(CellId cell) = 0;
};

struct CellConfig {
  CellId id;
  // may_route_via[p]: a vehicle may move from this cell to its neighbour at port p,
  // so that neighbour's table is an input of Algorithm 1 (one-way cells, bays).
  std::array<bool, kPortCount> may_route_via{};
  std::uint32_t key_count = 0;
  std::uint16_t max_diameter = 0;  // D of Algorithm 1
  SimDuration routing_period{2'000'000};
  SimDuration routing_phase{0};  // offset of this cell's rounds in [0, period)
  SimDuration heartbeat_period{3'000'000};
  SimDuration heartbeat_phase{0};
  SimDuration heartbeat_timeout{10'000'000};
};

enum class RecoveryState { Keep, Empty, Corrupt };

class Cell {
 public:
  Cell(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace);

  // Starts the periodic timers at this cell's next phase-aligned instants.
  void start();
  void on_timer(TimerKind kind);
  void on_message(Direction from, const CellMessage& message);
  void on_physical_connect(Direction port);
  void on_physical_disconnect(Direction port);

  // Memory corruption: garbage tables, garbage copies of the neighbours' tables, and
  // a detector that believes every plugged-in neighbour is up.
  void corrupt(Rng& rng);
  // Reboot after a crash, keeping the state `what` says (keep: its own tables;
  // empty: nothing; corrupt: garbage); call start() after.
  void recover(RecoveryState what, Rng& rng);

  CellId id() const { return config_.id; }
  const RoutingTable& routing() const { return table_; }
  const ConnectionDetector& connections() const { return detector_; }

 private:
  void routing_round();
  void heartbeat_round();
  void timeout_check();
  void corrupt_neighbour_copies(Rng& rng);
  DirectionSet ports_where(bool (ConnectionDetector::*is)(Direction) const) const;
  SimTime next_aligned(SimDuration phase, SimDuration period) const;

  CellConfig config_;
  CellEnvironment& env_;
  TableWorkspace& workspace_;
  RoutingTable table_;
  ConnectionDetector detector_;
  PortInputs latest_{};  // the latest table received on each port
};

}  // namespace afada
