#include "cells/bay_booking.hpp"

#include <algorithm>

namespace afada {

namespace {
// How long an entry waits for a booking's answer: a round trip over at most D hops.
SimDuration answer_time(std::uint16_t max_diameter) { return from_seconds(0.05 * max_diameter + 1.0); }
}  // namespace

bool BayBooking::vacant(bool held) const {
  const SimTime now = env_.now();
  return config_.is_bay && !held && !env_.floor_covered(id()) && !(booked_for_ && now < booked_for_->until) &&
         now >= unlet_until_;
}

void BayBooking::car_left(VehicleId v) {
  if (config_.is_bay && config_.reservation.book_bays && bay_car_ == v) {
    unlet_until_ = env_.now() + from_seconds(config_.reservation.bay_release_wait_s);
    bay_car_.reset();
  }
}

bool BayBooking::booked_against(VehicleId v) const {
  return booked_for_ && env_.now() < booked_for_->until && booked_for_->vehicle != v;
}

std::optional<Direction> BayBooking::down_bay_gradient(std::optional<Direction> except) {
  const std::uint16_t none = config_.max_diameter;
  std::array<Direction, kPortCount> best{};
  std::size_t n = 0;
  std::uint16_t lowest = none;
  for (Direction p : kDirections) {
    const auto i = index(p);
    const std::uint16_t d = routing_.neighbour_bay_distance(p);
    if (p == except || !routing_.detector().is_up(p) || !config_.may_route_via[i] || d >= none) continue;
    if (d < lowest) {
      lowest = d;
      n = 0;
    }
    if (d == lowest) best[n++] = p;
  }
  if (n == 0) return std::nullopt;
  return n == 1 ? best[0] : best[env_.protocol_rng().below(n)];
}

bool BayBooking::booked_entry(const VehicleAsk& ask, std::optional<CellId>& bay) {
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

void BayBooking::on_book_request(Direction from, const BookRequest& r, bool held) {
  BookReply answer{r.vehicle, r.seq, std::nullopt, r.back};
  answer.back.push_back(from);
  if (config_.is_bay) {
    if (vacant(held)) {
      booked_for_ = BookedFor{r.vehicle, env_.now() + from_seconds(config_.reservation.booking_lease_s)};
      routing_.bay_taken();  // no longer vacant: said at the next round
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

void BayBooking::pass_back(BookReply reply) {
  const Direction port = reply.back.back();
  reply.back.pop_back();
  env_.broadcast(id(), DirectionSet::only(port), std::move(reply));
}

void BayBooking::on_book_reply(const BookReply& r) {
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

void BayBooking::on_bay_freed(BayFreed f) {
  if (f.bay == id()) {
    unlet_until_ = SimTime{0};  // its last car is out: the bay may be let again
    return;
  }
  const std::uint8_t next = routing_.table().next(f.bay);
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
