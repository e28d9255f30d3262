// The neighbours' side of a cell's reservation part (cells/cell_reservation.hpp):
// requests granted, refused or forwarded ahead (steps 2-3, multi-step), the
// answers passed back, releases (step 7), leases and the reservation timer.
#include <algorithm>

#include "cells/cell_reservation.hpp"

namespace afada {

SimDuration ReservationTiming::use_deadline(int depth) const {
  return from_seconds(use_window_s + (depth - 1) * (move_time_max_s + hop_s));
}

const char* tie_break_name(ReservationParams::TieBreak t) {
  switch (t) {
    case ReservationParams::TieBreak::Random: return "random";
    case ReservationParams::TieBreak::Priority: return "priority";
    case ReservationParams::TieBreak::Inherit: return "inherit";
  }
  return "?";
}

SimDuration ReservationTiming::lease(int depth) const {
  return use_deadline(depth) + from_seconds(move_time_max_s + margin_s);
}

bool CellReservation::free_for(VehicleId v, std::uint32_t seq) const {
  if (config_.reservation.grant_always) return true;
  if (env_.floor_covered(id()) || booking_.booked_against(v)) return false;
  if (!hold_) return true;
  // The same vehicle's newer request replaces a promise it has given up on.
  return hold_->vehicle == v && !hold_->arrived && seq > hold_->seq;
}

void CellReservation::take_hold(const Hold& h) {
  if (hold_) ++env_.reservation_counters().superseded;
  free_hold();
  hold_ = h;
}

void CellReservation::free_hold() {
  hold_.reset();
  ahead_.reset();
  occupant_seq_ = 0;
  occupant_refusals_ = 0;
  occupant_yields_ = true;
  occupant_parked_ = false;
  clear_since_.reset();
  occupant_priority_.reset();
  inherited_.reset();
  head_.reset();
  tried_ = DirectionSet{};
  searched_.clear();
}

void CellReservation::forget_promises() {
  free_hold();
  claim_.reset();
  armed_at_ = SimTime::max();
  // Rule 4: every promise made in an earlier life lapses before a new one is made.
  quiet_until_ = env_.now() + config_.reservation.timing.lease(config_.reservation.horizon);
}

void CellReservation::arm(SimTime at) {
  if (at >= armed_at_) return;
  armed_at_ = at;
  env_.set_timer(id(), at, TimerKind::Reservation);
}

void CellReservation::answer_occupant() {
  Instruction i;
  i.seq = ahead_->seq;
  if (ahead_->granted > 0) {
    i.kind = Instruction::Kind::Move;  // step 4/6
    i.port = ahead_->port;
    i.chain = ahead_->seq;
    i.depth = 1;
    i.detour = ahead_->detour;
    i.onward = ahead_->onward;
  } else {
    i.kind = Instruction::Kind::Wait;  // step 5: the vehicle asks again after a while
    i.blocked = ahead_->port;
    i.soon = ahead_->refusal != ReserveReply::Refusal::Busy;
  }
  instruct(i);
}

void CellReservation::resolve_ahead(const ReserveReply& reply) {
  const std::uint8_t granted = reply.granted;
  ahead_->pending = false;
  ahead_->granted = granted;
  ahead_->refusal = reply.refusal;
  if (granted > 0 && config_.reservation.drive_through) ahead_->onward = reply.onward;
  if (ahead_->for_occupant) {
    if (granted == 0 && inherit_rule()) note_refusal(ahead_->port, reply);
    if (granted > 0) {
      occupant_refusals_ = 0;
    } else {
      ++occupant_refusals_;
      // Under priority, a vehicle stands firm against a lower-ranked moving one.
      occupant_yields_ = config_.reservation.tie_break == ReservationParams::TieBreak::Random || !reply.blocker ||
                         reply.blocker_parked || reply.blocker->value < hold_->vehicle.value;
    }
    answer_occupant();
  } else {
    ReserveReply r{.vehicle = hold_->vehicle,
                   .seq = hold_->seq,
                   .granted = static_cast<std::uint8_t>(std::min(1 + granted, 255))};
    r.onward = held_onward();
    env_.broadcast(id(), DirectionSet::only(*hold_->from), r);
  }
}

// Drive-through: the ports held beyond this cell for its hold's request (its own
// port ahead, then those beyond that), as a reply upstream names them.
std::vector<Direction> CellReservation::held_onward() const {
  if (!config_.reservation.drive_through || !ahead_ || ahead_->pending || ahead_->granted == 0) return {};
  std::vector<Direction> onward{ahead_->port};
  onward.insert(onward.end(), ahead_->onward.begin(), ahead_->onward.end());
  return onward;
}

void CellReservation::reply(Direction from, const ReserveRequest& r, std::uint8_t granted) {
  const ReservationParams& rp = config_.reservation;
  ReserveReply a{.vehicle = r.vehicle, .seq = r.seq, .granted = granted};
  if (granted > 1) a.onward = held_onward();
  if (granted == 0 && hold_ && hold_->vehicle != r.vehicle) {
    a.blocker = hold_->vehicle;
    a.blocker_parked = hold_->arrived && occupant_parked_;
    // A parked vehicle in the way, or (push) a waiting one of lower rank: ask it to
    // step aside (again at every refusal, in case the last request was lost).
    const bool waiting = hold_->arrived && occupant_refusals_ > 0 && !(ahead_ && ahead_->pending);
    const bool push = rp.push && rp.tie_break == ReservationParams::TieBreak::Priority && waiting &&
                      r.vehicle.value < hold_->vehicle.value;
    if (a.blocker_parked || push) {
      Instruction i;
      i.kind = Instruction::Kind::MakeWay;
      i.blocked = from;
      instruct(i);
    }
  }
  env_.broadcast(id(), DirectionSet::only(from), a);
}

void CellReservation::on_reserve_request(Direction from, const ReserveRequest& r) {
  if (hold_ && hold_->vehicle == r.vehicle && hold_->seq == r.seq && !hold_->arrived) {
    answer_duplicate(from, r);
    return;
  }
  if (grantable(from, r)) grant(from, r);
}

// The request the cell holds for: the answer the original got (or will get).
void CellReservation::answer_duplicate(Direction from, const ReserveRequest& r) {
  if (hold_->from != from) {
    reply(from, r, 0);  // the request came round a loop of stale routes
  } else if (!ahead_ || ahead_->seq != r.seq) {
    reply(from, r, 1);
  } else if (!ahead_->pending) {
    reply(from, r, static_cast<std::uint8_t>(std::min(1 + ahead_->granted, 255)));
  }  // else the answer follows when the cell ahead replies
}

bool CellReservation::grantable(Direction from, const ReserveRequest& r) {
  const ReservationParams& rp = config_.reservation;
  ReservationCounters& counters = env_.reservation_counters();
  if (env_.now() < quiet_until_ && !rp.grant_always) {
    ++counters.quiet_refusals;
    reply(from, r, 0);
    return false;
  }
  if (inherit_rule() && !rp.grant_always) {
    if (!free_for(r.vehicle, r.seq) || claimed_against(r.vehicle, r.priority)) {
      ++counters.refusals;
      env_.broadcast(id(), DirectionSet::only(from), refuse_ranked(from, r));
      return false;
    }
    note_claimant(r.vehicle);
    booking_.claimed_by(r.vehicle);  // it is here: a hold from now on
  } else if (!free_for(r.vehicle, r.seq)) {
    ++counters.refusals;
    reply(from, r, 0);
    return false;
  }
  return true;
}

void CellReservation::grant(Direction from, const ReserveRequest& r) {
  ++env_.reservation_counters().grants;
  SimTime lease_until = env_.now() + config_.reservation.timing.lease(r.depth);
  // A newer request of the same vehicle replaces its older promise here, but never
  // ends it sooner (the vehicle might still use the older one).
  if (hold_ && hold_->vehicle == r.vehicle) lease_until = std::max(lease_until, hold_->lease_until);
  take_hold(Hold{r.vehicle, r.seq, r.depth, lease_until, from, false, false});
  arm(hold_->lease_until);
  if (!forward_ahead(from, r)) reply(from, r, 1);
}

bool CellReservation::forward_ahead(Direction from, const ReserveRequest& r) {
  if (r.depth >= r.horizon || r.goal == id()) return false;
  const std::uint8_t next = routing_.table().next(r.goal);
  if (next >= kPortCount) return false;
  const auto port = static_cast<Direction>(next);
  if (port == from || !routing_.detector().is_up(port)) return false;
  ReserveRequest fwd = r;
  fwd.depth = static_cast<std::uint8_t>(r.depth + 1);
  // One hop's allowance for the way here and one for the way back; the rest
  // is what this cell may wait for the cell ahead.
  fwd.budget = std::max(SimDuration{0}, r.budget - 2 * r.hop_allowance);
  ahead_ = Ahead{r.seq, port, fwd.depth, true, 0, env_.now() + fwd.budget, false, false, ReserveReply::Refusal::Busy};
  env_.broadcast(id(), DirectionSet::only(port), fwd);
  arm(ahead_->reply_by);
  return true;
}

void CellReservation::on_reserve_reply(Direction from, const ReserveReply& r) {
  if (!ahead_ || !ahead_->pending || ahead_->seq != r.seq || ahead_->port != from || !hold_ ||
      hold_->vehicle != r.vehicle) {
    return;  // late, duplicated, or for a request this cell gave up
  }
  resolve_ahead(r);
}

void CellReservation::on_release(const ReleaseMessage& r) {
  if (hold_ && hold_->vehicle == r.vehicle && hold_->arrived && !env_.floor_covered(id())) free_hold();
}

void CellReservation::on_floor_changed() {
  if (env_.floor_covered(id())) {
    clear_since_.reset();
    return;
  }
  if (!hold_) return;
  if (hold_->arrived) {
    booking_.car_left(hold_->vehicle);
    if (hold_->leaving) {
      free_hold();
      return;
    }
    clear_since_ = env_.now();
    arm(env_.now() + from_seconds(config_.reservation.release_fallback_s));
  } else if (env_.now() >= hold_->lease_until) {
    ++env_.reservation_counters().lease_expiries;
    free_hold();
  }
}

void CellReservation::on_timer() {
  armed_at_ = SimTime::max();
  reservation_check();
}

void CellReservation::reservation_check() {
  const SimTime now = env_.now();
  ReservationCounters& counters = env_.reservation_counters();
  if (ahead_ && ahead_->pending && now >= ahead_->reply_by && hold_) {
    ++counters.reply_timeouts;
    routing_.suspect_neighbour(ahead_->port);  // suspicion on: routed around from now on
    resolve_ahead(ReserveReply{.vehicle = hold_->vehicle, .seq = ahead_->seq});
  }
  const bool covered = env_.floor_covered(id());
  if (hold_ && !hold_->arrived && now >= hold_->lease_until && !covered) {
    ++counters.lease_expiries;  // rule 3: the vehicle did not come in time
    free_hold();
  }
  const SimDuration fallback = from_seconds(config_.reservation.release_fallback_s);
  if (hold_ && hold_->arrived && !covered && clear_since_ && now >= *clear_since_ + fallback) {
    ++counters.release_fallbacks;  // the release was lost
    free_hold();
  }
  if (!hold_) return;
  if (ahead_ && ahead_->pending) arm(ahead_->reply_by);
  // A lease that ran out while a body is on the floor is judged when it leaves.
  if (!hold_->arrived && hold_->lease_until > now) arm(hold_->lease_until);
  if (hold_->arrived && clear_since_) arm(*clear_since_ + fallback);
}

}  // namespace afada
