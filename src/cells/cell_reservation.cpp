// The reservation protocol of a cell (cells/reservation.hpp has the design and the
// rules its safety rests on).
#include <algorithm>

#include "cells/cell.hpp"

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

std::uint16_t Cell::neighbour_dist(Direction port, CellId goal) const {
  const SnapshotPtr& t = latest_[index(port)];
  if (!t) return kNoRoute;
  return word_dist(t->words[workspace_.slot_of(goal.value)]);
}

bool Cell::free_for(VehicleId v, std::uint32_t seq) const {
  if (config_.reservation.grant_always) return true;
  if (env_.floor_covered(id()) || booked_against(v)) return false;
  if (!hold_) return true;
  // The same vehicle's newer request replaces a promise it has given up on.
  return hold_->vehicle == v && !hold_->arrived && seq > hold_->seq;
}

void Cell::take_hold(const Hold& h) {
  if (hold_) ++env_.reservation_counters().superseded;
  free_hold();
  hold_ = h;
}

void Cell::free_hold() {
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

void Cell::forget_promises() {
  free_hold();
  claim_.reset();
  armed_at_ = SimTime::max();
  // Rule 4: every promise made in an earlier life lapses before a new one is made.
  quiet_until_ = env_.now() + config_.reservation.timing.lease(config_.reservation.horizon);
}

void Cell::arm(SimTime at) {
  if (at >= armed_at_) return;
  armed_at_ = at;
  env_.set_timer(id(), at, TimerKind::Reservation);
}

void Cell::on_vehicle(const VehicleAsk& ask) {
  if (ask.leaving) {
    if (hold_ && hold_->vehicle == ask.vehicle) {
      hold_->leaving = true;
      if (!env_.floor_covered(id())) free_hold();
    }
    if (ask.bay) on_bay_freed(BayFreed{*ask.bay, 0});
    return;
  }
  if (ask.outside) {
    admit(ask);
    return;
  }
  if (!env_.floor_covered(id())) return;  // nobody stands here: a stray copy
  if (hold_ && hold_->vehicle != ask.vehicle) {
    // The floor is covered by the vehicle the cell holds for: an ask from another
    // one is a late copy from a vehicle that has moved on. Only a hold the cell
    // merely learnt from an ask (after a reboot) may have been learnt from such a
    // copy, and gives way to the vehicle that speaks now.
    const bool learnt = hold_->seq == 0 && !hold_->from;
    if (!learnt && !config_.reservation.grant_always) {
      ++env_.reservation_counters().stale_asks;
      return;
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
  if (ask.notice_only) return;
  if (ask.seq < occupant_seq_) return;  // an old ask, overtaken
  if (ask.seq == occupant_seq_) {       // a duplicate: the same answer again, no new enquiry
    if (ahead_ && ahead_->for_occupant && ahead_->seq == ask.seq && !ahead_->pending) answer_occupant();
    return;
  }
  occupant_seq_ = ask.seq;
  occupant_parked_ = false;
  if (inherit_rule()) {
    if (ask.priority) occupant_priority_ = ask.priority;
    if (inherited_ && env_.now() >= inherited_->until) {
      inherited_.reset();  // the vehicle it made way for asks no more
      head_.reset();
      tried_ = DirectionSet{};
      searched_.clear();
    }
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
  // A vehicle still looking for a bay asks for none of its destinations yet.
  if (ask.seek == BaySearch::None) {
    for (CellId g : ask.goals) {
      if (g == id()) {
        ahead_.reset();
        Instruction i;
        i.kind = Instruction::Kind::AtGoal;
        i.seq = ask.seq;
        i.goal = g;
        occupant_parked_ = ask.goals.size() == 1;  // its last destination, as far as this cell knows
        if (config_.is_bay) bay_car_ = hold_->vehicle;
        instruct(i);
        return;
      }
    }
  }
  // Multi-step: the cell ahead is already held for the request the vehicle came by.
  if (ask.chain != 0 && ask.chain == hold_->seq && ahead_ && !ahead_->for_occupant && ahead_->seq == ask.chain &&
      !ahead_->pending && ahead_->granted > 0) {
    Instruction i;
    i.kind = Instruction::Kind::Move;
    i.seq = ask.seq;
    i.port = ahead_->port;
    i.chain = ask.chain;
    i.depth = ahead_->depth;
    instruct(i);
    return;
  }
  if (inherit_rule()) {
    enquire_ranked(ask, false);
    return;
  }
  enquire(ask);
}

// The goal with the shortest route from here, if any has a route.
std::optional<CellId> Cell::nearest_goal(const std::vector<CellId>& goals) const {
  std::optional<CellId> goal;
  std::uint16_t best = config_.max_diameter;
  for (CellId g : goals) {
    const std::uint16_t d = table_.dist(g);
    if (d < best) {
      best = d;
      goal = g;
    }
  }
  return goal;
}

// Step 2: asks the neighbour at `port` to reserve itself (and, up to `horizon`, the
// cells after it) for the vehicle on this cell, and waits for the answer.
void Cell::send_request(const VehicleAsk& ask, CellId goal, Direction port, int horizon, bool detour,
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
void Cell::enquire(const VehicleAsk& ask) {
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
std::optional<std::pair<Direction, bool>> Cell::choose_port(CellId goal) {
  const std::uint8_t next = table_.next(goal);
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
    if (p == best || !detector_.is_usable(p) || !config_.may_route_via[index(p)] ||
        neighbour_dist(p, goal) >= config_.max_diameter) {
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
void Cell::tell_wait(std::uint32_t seq, bool unreachable) {
  Instruction i;
  i.kind = Instruction::Kind::Wait;
  i.seq = seq;
  i.unreachable = unreachable;
  instruct(i);
}

// Parking search, one cell at a time. A bay the vehicle stands on was promised to
// it (or it was placed there): its bay. Elsewhere the next cell is an adjacent bay
// that says it is vacant (greedy), or the neighbour with the shortest distance to
// a vacant bay (gradient), a random one of the best at ties. Greedy vehicles keep
// to the one-way aisles, a random way at forks, until they pass a vacant bay.
void Cell::seek_bay(const VehicleAsk& ask) {
  if (config_.is_bay) {
    ahead_.reset();
    Instruction i;
    i.kind = Instruction::Kind::AtGoal;
    i.seq = ask.seq;
    i.goal = id();
    occupant_parked_ = true;
    bay_car_ = hold_->vehicle;
    instruct(i);
    return;
  }
  const std::uint16_t none = config_.max_diameter;
  std::array<Direction, kPortCount> options{};
  std::size_t n = 0;
  const auto usable = [this](Direction p) { return detector_.is_up(p) && config_.may_route_via[index(p)]; };
  if (ask.seek == BaySearch::Greedy) {
    for (Direction p : kDirections) {
      if (usable(p) && config_.bay_at[index(p)] && latest_bay_[index(p)] == 0) options[n++] = p;
    }
  } else {
    std::uint16_t best = none;
    for (Direction p : kDirections) {
      if (!usable(p) || latest_bay_[index(p)] >= none) continue;
      if (latest_bay_[index(p)] < best) {
        best = latest_bay_[index(p)];
        n = 0;
      }
      if (latest_bay_[index(p)] == best) options[n++] = p;
    }
  }
  // No vacant bay adjacent (greedy), but one known further on: on along the aisle.
  // With none known from here (the lot is full), the vehicle is told there is no
  // way, and gives up: circling a full lot only fills the aisles that the vehicles
  // leaving their bays need.
  if (n == 0 && bay_dist_ < none) {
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
void Cell::make_way(const VehicleAsk& ask) {
  ahead_.reset();
  const CellId goal = nearest_goal(ask.goals).value_or(id());
  std::array<Direction, kPortCount> options{};
  std::size_t n = 0;
  for (Direction p : kDirections) {
    if (p != ask.make_way_avoid && detector_.is_up(p) && config_.may_route_via[index(p)] && latest_[index(p)] &&
        neighbour_dist(p, goal) < config_.max_diameter) {
      options[n++] = p;
    }
  }
  if (n == 0) {
    tell_wait(ask.seq, false);
    return;
  }
  send_request(ask, goal, options[env_.protocol_rng().below(n)], 1, true);
}

void Cell::answer_occupant() {
  Instruction i;
  i.seq = ahead_->seq;
  if (ahead_->granted > 0) {
    i.kind = Instruction::Kind::Move;  // step 4/6
    i.port = ahead_->port;
    i.chain = ahead_->seq;
    i.depth = 1;
    i.detour = ahead_->detour;
  } else {
    i.kind = Instruction::Kind::Wait;  // step 5: the vehicle asks again after a while
    i.blocked = ahead_->port;
    i.soon = ahead_->refusal != ReserveReply::Refusal::Busy;
  }
  instruct(i);
}

void Cell::resolve_ahead(const ReserveReply& reply) {
  const std::uint8_t granted = reply.granted;
  ahead_->pending = false;
  ahead_->granted = granted;
  ahead_->refusal = reply.refusal;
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
    const ReserveReply r{.vehicle = hold_->vehicle,
                         .seq = hold_->seq,
                         .granted = static_cast<std::uint8_t>(std::min(1 + granted, 255))};
    env_.broadcast(id(), DirectionSet::only(*hold_->from), r);
  }
}

void Cell::on_reserve_request(Direction from, const ReserveRequest& r) {
  const ReservationParams& rp = config_.reservation;
  ReservationCounters& counters = env_.reservation_counters();
  auto reply = [&](std::uint8_t granted) {
    ReserveReply a{.vehicle = r.vehicle, .seq = r.seq, .granted = granted};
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
  };
  if (hold_ && hold_->vehicle == r.vehicle && hold_->seq == r.seq && !hold_->arrived) {  // a duplicate
    if (hold_->from != from) {
      reply(0);  // the request came round a loop of stale routes
    } else if (!ahead_ || ahead_->seq != r.seq) {
      reply(1);
    } else if (!ahead_->pending) {
      reply(static_cast<std::uint8_t>(std::min(1 + ahead_->granted, 255)));
    }  // else the answer follows when the cell ahead replies
    return;
  }
  if (env_.now() < quiet_until_ && !rp.grant_always) {
    ++counters.quiet_refusals;
    reply(0);
    return;
  }
  if (inherit_rule() && !rp.grant_always) {
    if (!free_for(r.vehicle, r.seq) || claimed_against(r.vehicle, r.priority)) {
      ++counters.refusals;
      env_.broadcast(id(), DirectionSet::only(from), refuse_ranked(from, r));
      return;
    }
    note_claimant(r.vehicle);
    if (booked_for_ && booked_for_->vehicle == r.vehicle) booked_for_.reset();  // it is here: a hold from now on
  } else if (!free_for(r.vehicle, r.seq)) {
    ++counters.refusals;
    reply(0);
    return;
  }
  ++counters.grants;
  SimTime lease_until = env_.now() + rp.timing.lease(r.depth);
  // A newer request of the same vehicle replaces its older promise here, but never
  // ends it sooner (the vehicle might still use the older one).
  if (hold_ && hold_->vehicle == r.vehicle) lease_until = std::max(lease_until, hold_->lease_until);
  take_hold(Hold{r.vehicle, r.seq, r.depth, lease_until, from, false, false});
  arm(hold_->lease_until);
  if (r.depth < r.horizon && r.goal != id()) {
    const std::uint8_t next = table_.next(r.goal);
    if (next < kPortCount) {
      const auto port = static_cast<Direction>(next);
      if (port != from && detector_.is_up(port)) {
        ReserveRequest fwd = r;
        fwd.depth = static_cast<std::uint8_t>(r.depth + 1);
        // One hop's allowance for the way here and one for the way back; the rest
        // is what this cell may wait for the cell ahead.
        fwd.budget = std::max(SimDuration{0}, r.budget - 2 * r.hop_allowance);
        ahead_ = Ahead{r.seq, port, fwd.depth, true, 0, env_.now() + fwd.budget, false, false,
                       ReserveReply::Refusal::Busy};
        env_.broadcast(id(), DirectionSet::only(port), fwd);
        arm(ahead_->reply_by);
        return;
      }
    }
  }
  reply(1);
}

void Cell::on_reserve_reply(Direction from, const ReserveReply& r) {
  if (!ahead_ || !ahead_->pending || ahead_->seq != r.seq || ahead_->port != from || !hold_ ||
      hold_->vehicle != r.vehicle) {
    return;  // late, duplicated, or for a request this cell gave up
  }
  resolve_ahead(r);
}

void Cell::on_release(const ReleaseMessage& r) {
  if (hold_ && hold_->vehicle == r.vehicle && hold_->arrived && !env_.floor_covered(id())) free_hold();
}

void Cell::admit(const VehicleAsk& ask) {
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
  // kept for it (cell_booking.cpp; booked ahead while the entry is still taken).
  const bool seeking = ask.seek != BaySearch::None;
  const bool no_bay = seeking && bay_dist_ >= config_.max_diameter;
  std::optional<CellId> bay;
  const bool unbooked = seeking && rp.book_bays && !no_bay && !booked_entry(ask, bay);
  const bool claimed = inherit_rule() && claimed_against(ask.vehicle, std::nullopt);
  if ((env_.now() < quiet_until_ && !rp.grant_always) || no_bay || unbooked || claimed ||
      !free_for(ask.vehicle, ask.seq)) {
    ++env_.reservation_counters().refusals;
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
        claim_ = Claim{p, ask.vehicle, env_.now() + from_seconds(rp.inherit_s)};
      }
    }
    return;
  }
  if (bay) booking_.reset();
  ++env_.reservation_counters().grants;
  take_hold(Hold{ask.vehicle, ask.seq, 1, env_.now() + rp.timing.lease(1), std::nullopt, false, false, bay});
  arm(hold_->lease_until);
  i.kind = Instruction::Kind::Enter;
  i.chain = ask.seq;
  i.bay = bay;
  env_.send_to_vehicle(id(), ask.vehicle, i);
}

void Cell::on_floor_changed() {
  if (env_.floor_covered(id())) {
    clear_since_.reset();
    return;
  }
  if (!hold_) return;
  if (hold_->arrived && config_.is_bay && config_.reservation.book_bays && bay_car_ == hold_->vehicle) {
    unlet_until_ = env_.now() + from_seconds(config_.reservation.bay_release_wait_s);
    bay_car_.reset();
  }
  if (hold_->arrived) {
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

void Cell::reservation_check() {
  const SimTime now = env_.now();
  ReservationCounters& counters = env_.reservation_counters();
  if (ahead_ && ahead_->pending && now >= ahead_->reply_by && hold_) {
    ++counters.reply_timeouts;
    suspect_neighbour(ahead_->port);  // suspicion on: routed around from now on (cell.cpp)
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
