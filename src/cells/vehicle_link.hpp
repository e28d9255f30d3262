// The vehicle link between a vehicle and the cell under it (or the entry cell it
// waits at, outside): the vehicle's end, told the cell's instructions, and the
// cells' end as a vehicle uses it, implemented by the floor (cells/cell_network.hpp)
// and by the fakes of the unit tests. cells/reservation.hpp has what goes over it.
#pragma once

#include <optional>

#include "cells/reservation.hpp"
#include "core/ids.hpp"

namespace afada {

// A vehicle's end of the vehicle link: what the cell under it tells it.
class VehicleEndpoint {
 public:
  virtual void on_instruction(const Instruction& instruction) = 0;

 protected:
  ~VehicleEndpoint() = default;
};

// The cells' end, as a vehicle sees it.
class VehicleLink {
 public:
  // Where the instructions to vehicle `v` go, and (`entry`) where it waits outside.
  virtual void attach_vehicle(VehicleId v, VehicleEndpoint& endpoint, std::optional<Position> entry) = 0;
  // Where a vehicle outside the system waits to enter (its asks go to that cell).
  virtual void set_entry(VehicleId v, Position entry) = 0;
  // To the cell the vehicle stands on, or to its entry cell while outside.
  virtual void send_from_vehicle(VehicleId v, const VehicleAsk& ask) = 0;

 protected:
  ~VehicleLink() = default;
};

}  // namespace afada
