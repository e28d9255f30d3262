// A cell agent: a computing unit that sees only its own state and the messages of
// its four adjacent cells and of the vehicle on it. It is made of three parts,
// each with its own timers and messages, which this class composes and feeds:
//  - routing (cells/cell_routing.hpp): Algorithm 1 over the routing table
//    (cells/routing_table.hpp), heartbeats and connection detection
//    (cells/connection_detector.hpp), the distance to a vacant bay; its recomputes
//    may run on a second core (cells/recompute_pipeline.hpp);
//  - reservation (cells/cell_reservation.hpp): the paper's §III-B protocol, with
//    multi-step grants and the tie-break rules, the inheritance rule included
//    (cell_reservation.cpp, cell_reservation_asks.cpp, cell_inheritance.cpp);
//  - bay booking (cells/bay_booking.hpp): parking bays kept for vehicles let in.
// What a cell is given and what it says are in cells/cell_environment.hpp and
// cells/cell_messages.hpp; the messages and safety rules of the reservation
// protocol in cells/reservation.hpp.
#pragma once

#include <optional>

#include "cells/bay_booking.hpp"
#include "cells/cell_environment.hpp"
#include "cells/cell_messages.hpp"
#include "cells/cell_reservation.hpp"
#include "cells/cell_routing.hpp"

namespace afada {

class Cell {
 public:
  Cell(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace);
  Cell(const Cell&) = delete;
  Cell& operator=(const Cell&) = delete;

  // Starts the periodic timers at this cell's next phase-aligned instants.
  void start() { routing_.start(); }
  void on_timer(TimerKind kind);
  void on_message(Direction from, const CellMessage& message);
  void on_physical_connect(Direction port) { routing_.on_physical_connect(port); }
  void on_physical_disconnect(Direction port) { routing_.on_physical_disconnect(port); }
  // The vehicle link: a message from the vehicle on this cell (or waiting to enter).
  void on_vehicle(const VehicleAsk& ask) { reservation_.on_vehicle(ask); }
  // The floor sensor changed (a vehicle body came onto the floor or left it).
  void on_floor_changed() { reservation_.on_floor_changed(); }
  // A cell that comes back (recovers, or is plugged in again at run time) may have
  // promised its floor in an earlier life: it grants nothing for the longest lease.
  void forget_promises() { reservation_.forget_promises(); }

  // Memory corruption: garbage tables, garbage copies of the neighbours' tables, and
  // a detector that believes every plugged-in neighbour is up.
  void corrupt(Rng& rng) { routing_.corrupt(rng); }
  // Reboot after a crash, keeping the state `what` says (keep: its own tables;
  // empty: nothing; corrupt: garbage); call start() after.
  void recover(RecoveryState what, Rng& rng);

  CellId id() const { return config_.id; }
  // Asks the memory for the members every timer and message touches (the
  // configuration and the routing part's head, see the member order below).
  void prefetch() const {
    const char* p = reinterpret_cast<const char*>(this);
    for (int line = 0; line < 6; ++line) __builtin_prefetch(p + 64 * line);
  }
  const RoutingTable& routing() const { return routing_.table(); }
  const ConnectionDetector& connections() const { return routing_.detector(); }
  // Its distance to the nearest vacant bay, as it will next tell its neighbours
  // (>= D: none known). A bay says 0 while vacant and unpromised, else D: bays never
  // lead to bays, so the distance only runs through aisles.
  std::uint16_t bay_distance() const { return routing_.bay_distance(); }
  // The vehicle this cell is promised to or holds, if any (for tests and pictures).
  std::optional<VehicleId> reserved_for() const { return reservation_.reserved_for(); }

 private:
  bool vacant_bay() const { return booking_.vacant(reservation_.reserved_for().has_value()); }

  // The configuration first (read at every event), then the parts, each of
  // which refers to it; the routing part's table ends the routing part on a cache
  // line of its own.
  CellEnvironment& env_;
  CellConfig config_;
  CellRouting routing_;
  BayBooking booking_;
  CellReservation reservation_;
};

}  // namespace afada
