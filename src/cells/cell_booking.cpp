// Bay booking (ReservationParams::book_bays): an entry lets a vehicle that looks for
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
#include <algorithm>

#include "cells/cell.hpp"

namespace afada {

namespace {
// How long an entry waits for a booking's answer: a round trip over at most D hops.
SimDuration answer_time(std::uint16_t max_diameter) { return from_seconds(0.05 * max_diameter + 1.0); }
}  // namespace

bool Cell::booked_against(VehicleId v) const {
  return booked_for_ && env_.now() < booked_for_->until && booked_for_->vehicle != v;
}

std::optional<Direction> Cell::down_bay_gradient(std::optional<Direction> except) {
  const std::uint16_t none = config_.max_diameter;
  std::array<Direction, kPortCount> best{};
  std::size_t n = 0;
  std::uint16_t lowest = none;
  for (Direction p : kDirections) {
    const auto i = index(p);
    if (p == except || !detector_.is_up(p) || !config_.may_route_via[i] || latest_bay_[i] >= none) continue;
    if (latest_bay_[i] < lowest) {
      lowest = latest_bay_[i];
      n = 0;
    }
    if (latest_bay_[i] == lowest) best[n++] = p;
  }
  if (n == 0) return std::nullopt;
  return n == 1 ? best[0] : best[env_.protocol_rng().below(n)];
}

bool Cell::booked_entry(const VehicleAsk& ask, std::optional<CellId>& bay) {
  const SimTime now = env_.now();
  if (booking_ && now >= booking_->until) booking_.reset();  // lost, or its vehicle went away
  if (booking_ && booking_->vehicle == ask.vehicle && booking_->bay) {
    bay = booking_->bay;  // admit() drops the booking once it lets the vehicle in
    return true;
  }
  if (booking_) return false;  // one booking at a time: the others wait their turn
  const std::optional<Direction> port = down_bay_gradient(std::nullopt);
  if (!port) return false;
  booking_ = Booking{ask.vehicle, ++booking_seq_, std::nullopt, now + answer_time(config_.max_diameter)};
  env_.broadcast(id(), DirectionSet::only(*port), BookRequest{ask.vehicle, booking_->seq, {}});
  return false;
}

void Cell::on_book_request(Direction from, const BookRequest& r) {
  BookReply answer{r.vehicle, r.seq, std::nullopt, r.back};
  answer.back.push_back(from);
  if (config_.is_bay) {
    if (vacant_bay()) {
      booked_for_ = BookedFor{r.vehicle, env_.now() + from_seconds(config_.reservation.booking_lease_s)};
      bay_dist_ = config_.max_diameter;  // no longer vacant: said at the next round
      answer.bay = id();
    }
    pass_back(std::move(answer));
    return;
  }
  const std::optional<Direction> port = down_bay_gradient(from);
  if (!port || r.back.size() + 1 >= config_.max_diameter) {
    pass_back(std::move(answer));  // the gradient ran out (stale): no bay this time
    return;
  }
  BookRequest on = r;
  on.back.push_back(from);
  env_.broadcast(id(), DirectionSet::only(*port), std::move(on));
}

void Cell::pass_back(BookReply reply) {
  const Direction port = reply.back.back();
  reply.back.pop_back();
  env_.broadcast(id(), DirectionSet::only(port), std::move(reply));
}

void Cell::on_book_reply(const BookReply& r) {
  if (!r.back.empty()) {
    pass_back(r);
    return;
  }
  if (!booking_ || booking_->vehicle != r.vehicle || booking_->seq != r.seq || booking_->bay) return;  // stale
  if (!r.bay) {
    booking_.reset();  // taken meanwhile: the next ask books again
    return;
  }
  booking_->bay = r.bay;
  // The vehicle comes in within the bay's lease, or the booking is dropped here.
  booking_->until = env_.now() + from_seconds(config_.reservation.booking_lease_s);
}

}  // namespace afada

namespace afada {

void Cell::on_bay_freed(BayFreed f) {
  if (f.bay == id()) {
    unlet_until_ = SimTime{0};  // its last car is out: the bay may be let again
    return;
  }
  const std::uint8_t next = table_.next(f.bay);
  const bool origin = f.hops == 0;
  if (++f.hops >= config_.max_diameter) return;
  if (next < kPortCount) {
    env_.broadcast(id(), DirectionSet::only(static_cast<Direction>(next)), f);
  } else if (origin) {
    // No way from here to the bay (an exit that vehicles only leave by): the
    // neighbours that have one pass it on. A cell further on without a route drops
    // it, and the bay's wait ends it.
    env_.broadcast(id(), DirectionSet::all(), f);
  }
}

}  // namespace afada
