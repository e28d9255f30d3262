// A cell's bay booking part (ReservationParams::book_bays): at an entry, the
// booking of a vacant bay for a vehicle outside; at a bay, the vehicle it is kept
// for and whether it may be let again; at every cell, the BookRequest, BookReply
// and BayFreed messages passed on. cells/cell.hpp composes it with the routing and
// reservation parts.
//
// An entry lets a vehicle that looks for
// a bay in only once a vacant bay has been kept for it. Admitting on the mere
// knowledge that some bay is vacant lets in more vehicles than there are bays: the
// surplus fills the aisles that parked cars need to leave by, and a lot with dead
// ends or two-way aisles locks up. With booking, the vehicles inside never outnumber
// the bays by more than the cars on their way out.
//
// The entry sends a BookRequest down the cells' distance to the nearest vacant bay
// (the parking gradient); each cell passes it on to its nearest neighbour; the bay,
// if still vacant, keeps itself for the vehicle (it says it is no longer vacant and
// refuses every other vehicle) and answers along the way the request came. A lost
// request or answer is given up after a while and the entry books again; a kept bay
// whose vehicle never comes is free again after its lease.
#pragma once

#include <cstdint>
#include <optional>

#include "cells/cell_environment.hpp"
#include "cells/cell_routing.hpp"

namespace afada {

class BayBooking {
 public:
  // `config`, `env` and `routing` outlive the part (they are the cell's).
  BayBooking(const CellConfig& config, CellEnvironment& env, CellRouting& routing)
      : env_(env), config_(config), routing_(routing) {}

  // A bay that may be promised: nothing on it, not kept for a vehicle on its way,
  // not waiting for its last car to leave the system, and (`held`) not promised
  // by the reservation part.
  bool vacant(bool held) const;
  // At a bay: kept for a vehicle other than v.
  bool booked_against(VehicleId v) const;
  // At an entry: true when the vehicle may come in now (a bay is booked for it,
  // then in `bay`); otherwise a booking is started or under way.
  bool booked_entry(const VehicleAsk& ask, std::optional<CellId>& bay);
  // At an entry: the vehicle booked for came in; the next one may book.
  void admitted() { booking_.reset(); }
  // At a bay: the vehicle it was kept for is granted it, a hold from now on.
  void claimed_by(VehicleId v) {
    if (booked_for_ && booked_for_->vehicle == v) booked_for_.reset();
  }
  // At a bay: vehicle v parked here; it left the floor (the bay waits for BayFreed).
  void parked(VehicleId v) { bay_car_ = v; }
  void car_left(VehicleId v);

  void on_book_request(Direction from, const BookRequest& r, bool held);
  void on_book_reply(const BookReply& r);
  void on_bay_freed(BayFreed f);

 private:
  CellId id() const { return config_.id; }
  void pass_back(BookReply reply);
  std::optional<Direction> down_bay_gradient(std::optional<Direction> except);

  CellEnvironment& env_;
  const CellConfig& config_;
  CellRouting& routing_;
  struct Booking {  // at an entry: the bay being found, or found, for a vehicle outside
    VehicleId vehicle;
    std::uint32_t seq = 0;
    std::optional<CellId> bay;
    SimTime until{0};  // pending: the answer is given up after this; found: the vehicle must come by then
  };
  struct BookedFor {  // at a bay: kept for a vehicle on its way
    VehicleId vehicle;
    SimTime until{0};
  };
  std::optional<Booking> booking_;
  std::optional<BookedFor> booked_for_;
  SimTime unlet_until_{0};  // a bay its car has left: not let again before this (or BayFreed)
  std::optional<VehicleId> bay_car_;  // the car that parked here last
  std::uint32_t booking_seq_ = 0;
};

}  // namespace afada
