// The vehicle's side of a cell's reservation part (cells/cell_reservation.hpp):
// the asks of the vehicle on the cell, or waiting outside an entry, and the
// enquiries made for it (steps 1-2 and 4-8 of the paper's protocol).
#include <algorithm>

#include "cells/cell_reservation.hpp"

namespace afada {

void CellReservation::on_vehicle(const VehicleAsk& ask) {
  if (ask.leaving) {
    on_leaving(ask);
    return;
  }
  if (ask.outside) {
    admit(ask);
    return;
  }
  if (!take_occupant(ask)) return;
  if (ask.notice_only) {
    // "I am here", passing through or stepped aside: its rank, if it says one, is
    // the one this cell judges it by while it is here.
    if (inherit_rule() && ask.priority) occupant_priority_ = ask.priority;
    return;
  }
  if (!new_ask(ask)) return;
  occupant_parked_ = false;
  if (inherit_rule()) {
    if (ask.priority) occupant_priority_ = ask.priority;
    lapse_inheritance();
  }
  if (ask.make_way && !inherit_rule()) {
    make_way(ask);
    return;
  }
  // Inheritance rule: a vehicle that makes way moves off, even from its goal.
  const bool moving_away = inherit_rule() && (ask.make_way || inherited_);
  if (moving_away && !config_.is_bay) {
    enquire_ranked(ask, true);
    return;
  }
  if (ask.seek != BaySearch::None && (config_.is_bay || !inherit_rule())) {
    seek_bay(ask);
    return;
  }
  if (answer_at_goal(ask) || move_on_chain(ask)) return;
  if (inherit_rule()) {
    enquire_ranked(ask, false);
    return;
  }
  enquire(ask);
}

void CellReservation::on_leaving(const VehicleAsk& ask) {
  if (hold_ && hold_->vehicle == ask.vehicle) {
    hold_->leaving = true;
    if (!env_.floor_covered(id())) free_hold();
  }
  if (ask.bay) booking_.on_bay_freed(BayFreed{*ask.bay, 0});
}

bool CellReservation::take_occupant(const VehicleAsk& ask) {
  if (!env_.floor_covered(id())) return false;  // nobody stands here: a stray copy
  if (hold_ && hold_->vehicle != ask.vehicle) {
    // The floor is covered by the vehicle the cell holds for: an ask from another
    // one is a late copy from a vehicle that has moved on. Only a hold the cell
    // merely learnt from an ask (after a reboot) may have been learnt from such a
    // copy, and gives way to the vehicle that speaks now.
    const bool learnt = hold_->seq == 0 && !hold_->from;
    if (!learnt && !config_.reservation.grant_always) {
      ++env_.reservation_counters().stale_asks;
      return false;
    }
  }
  if (!hold_ || hold_->vehicle != ask.vehicle) {
    // A vehicle the cell promised to no one: placed at the start, or after a reboot.
    take_hold(Hold{ask.vehicle, 0, 0, SimTime{0}, std::nullopt, true, false});
  }
  if (!hold_->arrived) {
    hold_->arrived = true;  // step 7: the vehicle is here, its last cell is free
    if (hold_->from) env_.broadcast(id(), DirectionSet::only(*hold_->from), ReleaseMessage{ask.vehicle});
  }
  return true;
}

bool CellReservation::new_ask(const VehicleAsk& ask) {
  if (ask.seq < occupant_seq_) return false;  // an old ask, overtaken
  if (ask.seq == occupant_seq_) {             // a duplicate: the same answer again, no new enquiry
    if (ahead_ && ahead_->for_occupant && ahead_->seq == ask.seq && !ahead_->pending) answer_occupant();
    return false;
  }
  occupant_seq_ = ask.seq;
  return true;
}

void CellReservation::lapse_inheritance() {
  if (inherited_ && env_.now() >= inherited_->until) {
    inherited_.reset();  // the vehicle it made way for asks no more
    head_.reset();
    tried_ = DirectionSet{};
    searched_.clear();
  }
}

bool CellReservation::answer_at_goal(const VehicleAsk& ask) {
  // A vehicle still looking for a bay asks for none of its destinations yet.
  if (ask.seek != BaySearch::None) return false;
  for (CellId g : ask.goals) {
    if (g == id()) {
      ahead_.reset();
      Instruction i;
      i.kind = Instruction::Kind::AtGoal;
      i.seq = ask.seq;
      i.goal = g;
      occupant_parked_ = ask.goals.size() == 1;  // its last destination, as far as this cell knows
      if (config_.is_bay) booking_.parked(hold_->vehicle);
      instruct(i);
      return true;
    }
  }
  return false;
}

// Multi-step: the cell ahead is already held for the request the vehicle came by.
bool CellReservation::move_on_chain(const VehicleAsk& ask) {
  if (ask.chain == 0 || ask.chain != hold_->seq || !ahead_ || ahead_->for_occupant || ahead_->seq != ask.chain ||
      ahead_->pending || ahead_->granted == 0) {
    return false;
  }
  Instruction i;
  i.kind = Instruction::Kind::Move;
  i.seq = ask.seq;
  i.port = ahead_->port;
  i.chain = ask.chain;
  i.depth = ahead_->depth;
  i.onward = ahead_->onward;
  instruct(i);
  return true;
}

// The goal with the shortest route from here, if any has a route.
std::optional<CellId> CellReservation::nearest_goal(const std::vector<CellId>& goals) const {
  std::optional<CellId> goal;
  std::uint16_t best = config_.max_diameter;
  for (CellId g : goals) {
    const std::uint16_t d = routing_.table().dist(g);
    if (d < best) {
      best = d;
      goal = g;
    }
  }
  return goal;
}

// Step 2: asks the neighbour at `port` to reserve itself (and, up to `horizon`, the
// cells after it) for the vehicle on this cell, and waits for the answer.
void CellReservation::send_request(const VehicleAsk& ask, CellId goal, Direction port, int horizon, bool detour,
                                   ReserveRequest r) {
  r.vehicle = ask.vehicle;
  r.seq = ask.seq;
  r.goal = goal;
  r.depth = 1;
  r.horizon = static_cast<std::uint8_t>(std::clamp(horizon, 1, 255));
  r.budget = from_seconds(config_.reservation.reply_timeout_s);
  r.hop_allowance = r.budget / (2 * r.horizon);
  ahead_ = Ahead{ask.seq, port, 1, true, 0, env_.now() + r.budget, true, detour, ReserveReply::Refusal::Busy};
  ++env_.reservation_counters().requests;
  env_.broadcast(id(), DirectionSet::only(port), r);
  arm(ahead_->reply_by);
}

// Steps 2-3: ask a neighbour to reserve itself (and cells after it) for the vehicle.
void CellReservation::enquire(const VehicleAsk& ask) {
  ahead_.reset();  // an older enquiry's promises lapse, or the new request replaces them
  const std::optional<CellId> goal = nearest_goal(ask.goals);
  const auto choice = goal ? choose_port(*goal) : std::nullopt;
  if (!choice) {
    tell_wait(ask.seq, true);
    return;
  }
  send_request(ask, *goal, choice->first, config_.reservation.horizon, choice->second);
}

// next_i[g]; after a refusal, with probability random_choice, a random other
// neighbour that is up, may be driven to and has a route to g itself, preferring
// any other to the cell the vehicle came from (a side pocket before backing up).
std::optional<std::pair<Direction, bool>> CellReservation::choose_port(CellId goal) {
  const std::uint8_t next = routing_.table().next(goal);
  if (next >= kPortCount) return std::nullopt;
  const auto best = static_cast<Direction>(next);
  if (occupant_refusals_ == 0 || !occupant_yields_ ||
      !env_.protocol_rng().bernoulli(config_.reservation.random_choice)) {
    return std::pair{best, false};
  }
  std::array<Direction, kPortCount> others{};
  std::size_t n = 0;
  bool back = false;
  for (Direction p : kDirections) {
    if (p == best || !routing_.detector().is_usable(p) || !config_.may_route_via[index(p)] ||
        routing_.neighbour_dist(p, goal) >= config_.max_diameter) {
      continue;
    }
    if (hold_->from == p) {
      back = true;
    } else {
      others[n++] = p;
    }
  }
  if (n == 0 && back) others[n++] = *hold_->from;
  if (n == 0) return std::pair{best, false};
  return std::pair{others[env_.protocol_rng().below(n)], true};
}

// "Ask again later" to the vehicle on this cell; `unreachable`: no way from here.
void CellReservation::tell_wait(std::uint32_t seq, bool unreachable) {
  Instruction i;
  i.kind = Instruction::Kind::Wait;
  i.seq = seq;
  i.unreachable = unreachable;
  instruct(i);
}

// A bay the vehicle stands on was promised to it (or it was placed there): its bay.
void CellReservation::park_in_bay(const VehicleAsk& ask) {
  ahead_.reset();
  Instruction i;
  i.kind = Instruction::Kind::AtGoal;
  i.seq = ask.seq;
  i.goal = id();
  occupant_parked_ = true;
  booking_.parked(hold_->vehicle);
  instruct(i);
}

// Parking search, one cell at a time: at a bay, park_in_bay. Elsewhere the next
// cell is an adjacent bay that says it is vacant (greedy), or the neighbour with
// the shortest distance to a vacant bay (gradient), a random one of the best at
// ties. Greedy vehicles keep to the one-way aisles, a random way at forks, until
// they pass a vacant bay.
void CellReservation::seek_bay(const VehicleAsk& ask) {
  if (config_.is_bay) {
    park_in_bay(ask);
    return;
  }
  const std::uint16_t none = config_.max_diameter;
  std::array<Direction, kPortCount> options{};
  std::size_t n = 0;
  const auto usable = [this](Direction p) { return routing_.detector().is_up(p) && config_.may_route_via[index(p)]; };
  if (ask.seek == BaySearch::Greedy) {
    for (Direction p : kDirections) {
      if (usable(p) && config_.bay_at[index(p)] && routing_.neighbour_bay_distance(p) == 0) options[n++] = p;
    }
  } else {
    std::uint16_t best = none;
    for (Direction p : kDirections) {
      const std::uint16_t d = routing_.neighbour_bay_distance(p);
      if (!usable(p) || d >= none) continue;
      if (d < best) {
        best = d;
        n = 0;
      }
      if (d == best) options[n++] = p;
    }
  }
  // No vacant bay adjacent (greedy), but one known further on: on along the aisle.
  // With none known from here (the lot is full), the vehicle is told there is no
  // way, and gives up: circling a full lot only fills the aisles that the vehicles
  // leaving their bays need.
  if (n == 0 && routing_.bay_distance() < none) {
    for (Direction p : kDirections) {
      if (usable(p) && !config_.bay_at[index(p)]) options[n++] = p;
    }
  }
  if (n == 0) {
    tell_wait(ask.seq, true);
    return;
  }
  const Direction port = n == 1 ? options[0] : options[env_.protocol_rng().below(n)];
  send_request(ask, id(), port, 1, false);  // one step: no goal to forward the request to
}

// A vehicle asked to make way steps onto a random neighbour that is not the side
// the request came from and still has a route to its goal (a parked vehicle's goal
// is this cell), and comes back or goes on from there.
void CellReservation::make_way(const VehicleAsk& ask) {
  ahead_.reset();
  const CellId goal = nearest_goal(ask.goals).value_or(id());
  std::array<Direction, kPortCount> options{};
  std::size_t n = 0;
  for (Direction p : kDirections) {
    if (p != ask.make_way_avoid && routing_.detector().is_up(p) && config_.may_route_via[index(p)] &&
        routing_.has_table_from(p) && routing_.neighbour_dist(p, goal) < config_.max_diameter) {
      options[n++] = p;
    }
  }
  if (n == 0) {
    tell_wait(ask.seq, false);
    return;
  }
  send_request(ask, goal, options[env_.protocol_rng().below(n)], 1, true);
}

void CellReservation::admit(const VehicleAsk& ask) {
  const ReservationParams& rp = config_.reservation;
  Instruction i;
  i.seq = ask.seq;
  if (hold_ && hold_->vehicle == ask.vehicle && hold_->seq == ask.seq && !hold_->arrived) {  // a duplicate
    i.kind = Instruction::Kind::Enter;
    i.chain = ask.seq;
    i.bay = hold_->bay;
    env_.send_to_vehicle(id(), ask.vehicle, i);
    return;
  }
  // A vehicle looking for a bay comes in only while the cells know of a vacant one
  // (else it waits outside: the entry queue), and with booking only once one is
  // kept for it (cells/bay_booking.hpp; booked ahead while the entry is still taken).
  const bool seeking = ask.seek != BaySearch::None;
  const bool no_bay = seeking && routing_.bay_distance() >= config_.max_diameter;
  std::optional<CellId> bay;
  const bool unbooked = seeking && rp.book_bays && !no_bay && !booking_.booked_entry(ask, bay);
  const bool claimed = inherit_rule() && claimed_against(ask.vehicle, std::nullopt);
  if ((env_.now() < quiet_until_ && !rp.grant_always) || no_bay || unbooked || claimed ||
      !free_for(ask.vehicle, ask.seq)) {
    refuse_entry(ask, unbooked, claimed);
    return;
  }
  if (bay) booking_.admitted();
  ++env_.reservation_counters().grants;
  take_hold(Hold{ask.vehicle, ask.seq, 1, env_.now() + rp.timing.lease(1), std::nullopt, false, false, bay});
  arm(hold_->lease_until);
  i.kind = Instruction::Kind::Enter;
  i.chain = ask.seq;
  i.bay = bay;
  env_.send_to_vehicle(id(), ask.vehicle, i);
}

void CellReservation::refuse_entry(const VehicleAsk& ask, bool unbooked, bool claimed) {
  ++env_.reservation_counters().refusals;
  Instruction i;
  i.seq = ask.seq;
  i.kind = Instruction::Kind::Wait;
  i.soon = unbooked;
  env_.send_to_vehicle(id(), ask.vehicle, i);
  if (hold_ && hold_->vehicle != ask.vehicle && hold_->arrived && occupant_parked_) {
    Instruction m;  // a parked vehicle on the entry: let the newcomer in
    m.kind = Instruction::Kind::MakeWay;
    instruct(m);
    // Under the inheritance rule the cell is then kept for the newcomer, or the
    // vehicle that stepped off would come straight back before it asks again. Not
    // on an exit: a vehicle parked there is on its way out of the system anyway,
    // and the vehicles inside heading out keep their turn.
    if (inherit_rule() && !config_.is_exit && !claimed) {
      const Priority p = ask.priority.value_or(Priority{1, env_.now().count(), ask.vehicle.value});
      claim_ = Claim{p, ask.vehicle, env_.now() + from_seconds(config_.reservation.inherit_s)};
    }
  }
}

}  // namespace afada
