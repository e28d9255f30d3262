// The inheritance rule of the reservation protocol (ReservationParams::TieBreak::
// Inherit): Causal-PIBT's priority inheritance and backtracking, run by the cells
// for the vehicles on them. cells/reservation.hpp has the protocol and its safety
// rules, which this rule leaves as they are: it only decides whom to ask, when a
// vehicle must make way, and whom a free cell may be granted to.
//
// A cell asked for its floor by a vehicle that outranks its own vehicle makes its
// vehicle take that rank ("inherit") and move out of the way, onto a neighbour that
// is neither the asker's side nor a cell the search has already visited; that
// neighbour's vehicle may be pushed in turn. A cell whose vehicle has no such way
// out answers "stuck" with the cells searched, and the asker tries its next way.
// While its vehicle clears the way the cell is kept for the higher vehicle: no
// lower one is granted it.
#include <algorithm>
#include <limits>

#include "cells/cell_reservation.hpp"

namespace afada {

bool outranks(const Priority& a, const Priority& b) {
  if (a.level != b.level) return a.level > b.level;
  if (a.since_us != b.since_us) return a.since_us < b.since_us;
  return a.vehicle < b.vehicle;
}

namespace {
// Plain refusals by a higher vehicle before the vehicle's cell chooses afresh.
constexpr std::uint8_t kBusyBeforeRechoice = 4;

bool contains(const std::vector<CellId>& cells, CellId c) { return std::find(cells.begin(), cells.end(), c) != cells.end(); }

void merge_into(std::vector<CellId>& into, const std::vector<CellId>& more) {
  for (CellId c : more) {
    if (!contains(into, c)) into.push_back(c);
  }
}
}  // namespace

Priority CellReservation::occupant_rank() const {
  if (inherited_) return inherited_->priority;
  // At its last destination it has nothing to do: the lowest level.
  if (occupant_parked_) return Priority{0, 0, hold_ ? hold_->vehicle.value : 0};
  if (occupant_priority_) return *occupant_priority_;
  // A vehicle that has not told its rank (found on the floor after a reboot): the
  // lowest of its id, so that it can always be asked to make way.
  return Priority{0, 0, hold_ ? hold_->vehicle.value : 0};
}

bool CellReservation::claimed_against(VehicleId v, const std::optional<Priority>& p) const {
  if (!claim_ || env_.now() >= claim_->until || claim_->vehicle == v) return false;
  return !p || outranks(claim_->priority, *p);
}

void CellReservation::note_claimant(VehicleId v) {
  if (claim_ && claim_->vehicle == v) claim_.reset();
}

std::vector<CellId> CellReservation::search_for_request() const {
  std::vector<CellId> s = inherited_ ? inherited_->searched : searched_;
  if (!contains(s, id())) s.push_back(id());
  return s;
}

ReserveReply CellReservation::refuse_ranked(Direction from, const ReserveRequest& r) {
  ReserveReply a = refusal_for(from, r);
  // Whoever is refused here, the highest of them is the one this cell goes to
  // when it is free (Causal-PIBT: among those that request a node the highest
  // wins), and an entry lets nobody in from outside meanwhile: the vehicles
  // inside first.
  if (r.priority && a.refusal != ReserveReply::Refusal::Stuck &&
      (!claim_ || env_.now() >= claim_->until || claim_->vehicle == r.vehicle ||
       outranks(*r.priority, claim_->priority))) {
    claim_ = Claim{*r.priority, r.vehicle, env_.now() + from_seconds(config_.reservation.inherit_s)};
  }
  return a;
}

ReserveReply CellReservation::refusal_for(Direction from, const ReserveRequest& r) {
  ReserveReply a{.vehicle = r.vehicle, .seq = r.seq};
  if (hold_ && hold_->vehicle != r.vehicle) {
    a.blocker = hold_->vehicle;
    a.blocker_parked = hold_->arrived && occupant_parked_;
  }
  if (std::optional<ReserveReply> plain = refusal_without_push(from, r, a)) return *plain;
  inherit(from, r);
  a.refusal = ReserveReply::Refusal::Clearing;
  return a;
}

ReserveReply CellReservation::stuck(const ReserveReply& a, const std::vector<CellId>& searched) {
  ++env_.reservation_counters().backtracks;
  ReserveReply s = a;
  s.refusal = ReserveReply::Refusal::Stuck;
  s.searched = searched;
  return s;
}

std::optional<ReserveReply> CellReservation::refusal_without_push(Direction from, const ReserveRequest& r,
                                                                  ReserveReply a) {
  const SimTime now = env_.now();
  // A bay kept for another vehicle: no way through.
  if (booking_.booked_against(r.vehicle) && !hold_) return stuck(a, r.searched);
  // Only a vehicle standing here can be moved; a promise to one on its way is kept.
  if (!hold_ || !hold_->arrived || hold_->vehicle == r.vehicle) return a;
  if (ahead_ && ahead_->for_occupant && !ahead_->pending && ahead_->granted > 0) {
    a.refusal = ReserveReply::Refusal::Clearing;  // it has been told to move on
    return a;
  }
  if (inherited_ && now >= inherited_->until) inherited_.reset();
  const bool from_parent = inherited_ && inherited_->parent == from;
  if (from_parent && inherited_->stuck) return stuck(a, inherited_->searched);
  // A vehicle parked in a bay stays for its dwell: a bay is nobody's way through;
  // nor is a bay kept for another vehicle.
  const bool immovable = config_.is_bay && (occupant_parked_ || booking_.booked_against(r.vehicle));
  // A vehicle that already makes way for the same higher vehicle, asked by another
  // cell of that search: it is part of the search, not a way out of it.
  const bool same_search = inherited_ && !from_parent && r.priority && inherited_->priority.vehicle == r.priority->vehicle &&
                           inherited_->priority.since_us == r.priority->since_us;
  const bool pushed_back = immovable || same_search || contains(r.searched, id());
  if (r.priority && !pushed_back && outranks(*r.priority, occupant_rank())) return std::nullopt;
  if (pushed_back) {
    // Pushed back into the search that pushes, or into a bay: no way through here.
    ReserveReply s = stuck(a, r.searched);
    if (!contains(s.searched, id())) s.searched.push_back(id());
    return s;
  }
  if (from_parent) {
    inherited_->until = now + from_seconds(config_.reservation.inherit_s);  // the same vehicle asks again: it still waits
    a.refusal = ReserveReply::Refusal::Clearing;
  }
  return a;
}

// Inherit: take the asker's rank and the search it is part of, and make way.
void CellReservation::inherit(Direction from, const ReserveRequest& r) {
  const SimTime now = env_.now();
  const SimDuration keep = from_seconds(config_.reservation.inherit_s);
  const bool fresh = !(inherited_ && inherited_->parent == from);
  if (fresh) {
    ++env_.reservation_counters().inheritances;
    inherited_ = Inherited{*r.priority, from, r.searched, now + keep, false};
    if (!contains(inherited_->searched, id())) inherited_->searched.push_back(id());
    tried_ = DirectionSet{};
    searched_.clear();
    head_.reset();
    Instruction i;
    i.kind = Instruction::Kind::MakeWay;
    i.blocked = from;
    instruct(i);
  } else {
    inherited_->priority = *r.priority;
    inherited_->until = now + keep;
    merge_into(inherited_->searched, r.searched);
  }
}

// Causal-PIBT: a vehicle keeps requesting the node it chose until it gets it or
// is told there is no way there; switching at every ask would start a second
// search beside the first.
bool CellReservation::keeps_head(const std::vector<CellId>& searched) const {
  return head_ && !tried_.contains(*head_) && routing_.detector().is_usable(*head_) &&
         !(inherited_ && *head_ == inherited_->parent) &&
         !(config_.neighbour_at[index(*head_)] && contains(searched, *config_.neighbour_at[index(*head_)]));
}

std::optional<std::uint16_t> CellReservation::port_key(Direction p, const std::optional<CellId>& goal, BaySearch seek,
                                                       bool moving_away, const std::optional<CellId>& own_bay,
                                                       const std::vector<CellId>& searched) const {
  const std::uint16_t none = config_.max_diameter;
  const auto i = index(p);
  if (!routing_.detector().is_usable(p) || !config_.may_route_via[i] || tried_.contains(p)) return std::nullopt;
  if (inherited_ && p == inherited_->parent) return std::nullopt;
  if (config_.neighbour_at[i] && contains(searched, *config_.neighbour_at[i])) return std::nullopt;
  // Making way, never onto a way out that is not the vehicle's own: it would
  // stand in the one cell that the cars leaving there need, with no way on.
  if (moving_away && config_.exit_at[i] && !(goal && config_.neighbour_at[i] == goal)) return std::nullopt;
  const std::uint16_t bay = routing_.neighbour_bay_distance(p);
  std::uint16_t key = none;
  if (goal) {
    key = routing_.neighbour_dist(p, *goal);
    if (!routing_.has_table_from(p)) key = none;
  } else if (seek == BaySearch::Gradient) {
    key = bay;
    // Making way, any aisle cell will do, the nearer a vacant bay the better.
    if (key >= none && moving_away && !config_.bay_at[i]) key = static_cast<std::uint16_t>(none - 1);
  } else if (seek == BaySearch::Greedy) {
    if (config_.bay_at[i]) {
      key = bay == 0 ? 0 : none;
    } else if (routing_.bay_distance() < none || moving_away) {
      key = 1;
    }
  }
  if (key >= none) return std::nullopt;
  // A free bay beside the way (a vacant one, or the one the vehicle has just
  // left) is a pocket: the vehicle that pushes goes on past it, where one pushed
  // along an aisle ahead of it is pushed again, and in a dead-end aisle to its
  // end. Making way, a pocket comes first among ways equally far from the goal.
  const bool pocket = config_.bay_at[i] && (bay == 0 || (own_bay && config_.neighbour_at[i] == own_bay));
  // Not making way, the ways one farther from the goal than this cell lead back
  // through it (a bay, the rest of a dead end): they come after the ways nearer
  // and after real detours, and among them a pocket first.
  std::uint16_t rank_class = 0;
  if (!moving_away && goal && key == routing_.table().dist(*goal) + 1) rank_class = 1;
  return static_cast<std::uint16_t>((rank_class << 14U) | (2U * key + ((moving_away || rank_class) && pocket ? 0U : 1U)));
}

std::optional<Direction> CellReservation::ranked_port(const std::optional<CellId>& goal, BaySearch seek,
                                                     bool moving_away, const std::optional<CellId>& own_bay) {
  const std::vector<CellId>& searched = inherited_ ? inherited_->searched : searched_;
  if (keeps_head(searched)) return head_;
  head_.reset();
  std::array<std::pair<std::uint16_t, Direction>, kPortCount> options{};
  std::size_t n = 0;
  for (Direction p : kDirections) {
    if (const std::optional<std::uint16_t> key = port_key(p, goal, seek, moving_away, own_bay, searched)) {
      options[n++] = {*key, p};
    }
  }
  if (n == 0) return std::nullopt;
  std::uint16_t best = std::numeric_limits<std::uint16_t>::max();
  for (std::size_t k = 0; k < n; ++k) best = std::min(best, options[k].first);
  std::array<Direction, kPortCount> ties{};
  std::size_t t = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (options[k].first == best) ties[t++] = options[k].second;
  }
  head_ = t == 1 ? ties[0] : ties[env_.protocol_rng().below(t)];
  head_busy_ = 0;
  return head_;
}

void CellReservation::enquire_ranked(const VehicleAsk& ask, bool moving_away) {
  ahead_.reset();
  std::optional<CellId> goal;
  if (ask.seek == BaySearch::None) {
    goal = nearest_goal(ask.goals);
    // A vehicle with no destination left makes way towards cells it can come back from.
    if (!goal && ask.goals.empty()) goal = id();
  }
  std::optional<Direction> port = ranked_port(goal, ask.seek, moving_away, ask.bay);
  if (!port && !inherited_ && !tried_.empty()) {
    // Every way was found stuck: start the search afresh (others may have moved).
    tried_ = DirectionSet{};
    searched_.clear();
    port = ranked_port(goal, ask.seek, moving_away, ask.bay);
  }
  if (!port) {
    // Making way with nowhere to go: the parent hears it at its next ask. Otherwise
    // no cell leads on from here at all.
    if (inherited_) inherited_->stuck = true;
    tell_wait(ask.seq, !inherited_);
    return;
  }
  ReserveRequest r;
  r.priority = occupant_rank();
  r.searched = search_for_request();
  // A bay search reserves one cell at a time: it has no goal to forward along.
  const int horizon = goal ? config_.reservation.horizon : 1;
  send_request(ask, goal.value_or(id()), *port, horizon, false, std::move(r));
}

void CellReservation::note_refusal(Direction from, const ReserveReply& reply) {
  if (reply.refusal == ReserveReply::Refusal::Stuck) {
    take_backtrack(from, reply);
  } else if (reply.refusal == ReserveReply::Refusal::Busy && head_ == from && ++head_busy_ >= kBusyBeforeRechoice) {
    head_.reset();  // long refused by a higher vehicle: look again at the other ways
  }
}

void CellReservation::take_backtrack(Direction from, const ReserveReply& reply) {
  if (head_ == from) head_.reset();
  tried_.insert(from);
  merge_into(inherited_ ? inherited_->searched : searched_, reply.searched);
}

}  // namespace afada
