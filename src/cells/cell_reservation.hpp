// A cell's reservation part: the protocol of the paper's §III-B as one cell runs
// it (cells/reservation.hpp has the messages and the four safety rules,
// docs/reservation-protocol.md the whole story). It acts for one vehicle at a
// time, the one it is promised to or that stands on it, and is made of:
//  - the vehicle's side (cell_reservation_asks.cpp): its asks, the enquiry to the
//    neighbour it should move to (next_i[g], or the random choice after a
//    refusal), a bay search, making way, and letting a vehicle in from outside;
//  - the neighbours' side (cell_reservation.cpp): requests granted or refused,
//    forwarded ahead (multi-step), replies, releases, leases and timers;
//  - the inheritance rule (cell_inheritance.cpp): ranks, pushes, backtracking and
//    the claims that keep a free cell for the highest vehicle refused.
// cells/cell.hpp composes it with the routing and bay booking parts.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "cells/bay_booking.hpp"
#include "cells/cell_environment.hpp"
#include "cells/cell_routing.hpp"
#include "cells/reservation.hpp"

namespace afada {

class CellReservation {
 public:
  // `config`, `env`, `routing` and `booking` outlive the part (they are the cell's).
  CellReservation(const CellConfig& config, CellEnvironment& env, CellRouting& routing, BayBooking& booking)
      : env_(env), config_(config), routing_(routing), booking_(booking) {}

  // The vehicle link: a message from the vehicle on this cell (or waiting to enter).
  void on_vehicle(const VehicleAsk& ask);
  void on_reserve_request(Direction from, const ReserveRequest& r);
  void on_reserve_reply(Direction from, const ReserveReply& r);
  void on_release(const ReleaseMessage& r);
  // The floor sensor changed (a vehicle body came onto the floor or left it).
  void on_floor_changed();
  // TimerKind::Reservation: replies overdue, leases over, releases lost.
  void on_timer();
  // A cell that comes back (recovers, or is plugged in again at run time) may have
  // promised its floor in an earlier life: it grants nothing for the longest lease.
  void forget_promises();

  // The vehicle this cell is promised to or holds, if any.
  std::optional<VehicleId> reserved_for() const {
    return hold_ ? std::optional<VehicleId>(hold_->vehicle) : std::nullopt;
  }

 private:
  struct Hold {
    VehicleId vehicle;
    std::uint32_t seq = 0;  // the request that reserved the cell (0: found on the floor)
    std::uint8_t depth = 0;
    SimTime lease_until{0};
    std::optional<Direction> from;  // the cell that asked on the vehicle's behalf
    bool arrived = false;           // the vehicle has spoken from this floor
    bool leaving = false;           // it said it leaves the system from here
    std::optional<CellId> bay{};    // let in from outside with this bay booked for it
  };
  struct Ahead {  // the request this cell sent on for its vehicle
    std::uint32_t seq = 0;
    Direction port = Direction::North;
    std::uint8_t depth = 1;  // of the cell asked
    bool pending = true;
    std::uint8_t granted = 0;  // cells held from the one asked on
    SimTime reply_by{0};
    bool for_occupant = true;  // false: forwarded for a chain through this cell
    bool detour = false;       // not next_i[g]: the random choice after a refusal
    ReserveReply::Refusal refusal = ReserveReply::Refusal::Busy;  // of the answer, when refused
    std::vector<Direction> onward{};  // drive-through: the ports held beyond the cell asked
  };
  CellId id() const { return config_.id; }
  void instruct(const Instruction& i) { env_.send_to_vehicle(id(), hold_->vehicle, i); }

  // The vehicle's side (cell_reservation_asks.cpp), on_vehicle's steps in order.
  void on_leaving(const VehicleAsk& ask);
  // Whether the ask is from the vehicle on the floor (learnt as the holder if the
  // cell held for no one): false for a stray or late copy.
  bool take_occupant(const VehicleAsk& ask);
  // Whether the ask is new (not a duplicate or an overtaken one); a duplicate gets
  // the answer the original got.
  bool new_ask(const VehicleAsk& ask);
  void lapse_inheritance();
  bool answer_at_goal(const VehicleAsk& ask);
  bool move_on_chain(const VehicleAsk& ask);
  void admit(const VehicleAsk& ask);
  void refuse_entry(const VehicleAsk& ask, bool unbooked, bool claimed);
  std::optional<CellId> nearest_goal(const std::vector<CellId>& goals) const;
  // `r` brings the inheritance rule's fields (priority, searched); the rest is set here.
  void send_request(const VehicleAsk& ask, CellId goal, Direction port, int horizon, bool detour,
                    ReserveRequest r = {});
  void enquire(const VehicleAsk& ask);
  // The port to ask, and whether it is a detour (not next_i[g]).
  std::optional<std::pair<Direction, bool>> choose_port(CellId goal);
  void make_way(const VehicleAsk& ask);
  void seek_bay(const VehicleAsk& ask);
  void park_in_bay(const VehicleAsk& ask);
  void tell_wait(std::uint32_t seq, bool unreachable);

  // The neighbours' side (cell_reservation.cpp).
  bool free_for(VehicleId v, std::uint32_t seq) const;
  void take_hold(const Hold& h);
  void free_hold();
  void arm(SimTime at);
  // The plain answer to a request: `granted` cells held for it (0: refused, and a
  // parked or pushable vehicle in the way is asked to make way).
  void reply(Direction from, const ReserveRequest& r, std::uint8_t granted);
  std::vector<Direction> held_onward() const;
  void answer_duplicate(Direction from, const ReserveRequest& r);
  // Whether the request may be granted; if not, the refusal is sent.
  bool grantable(Direction from, const ReserveRequest& r);
  void grant(Direction from, const ReserveRequest& r);
  // Multi-step: passes the request granted here on along next[g]; false when the
  // chain ends here.
  bool forward_ahead(Direction from, const ReserveRequest& r);
  void resolve_ahead(const ReserveReply& reply);
  void answer_occupant();
  void reservation_check();

  // The inheritance rule (cell_inheritance.cpp).
  bool inherit_rule() const { return config_.reservation.tie_break == ReservationParams::TieBreak::Inherit; }
  Priority occupant_rank() const;
  // The answer to a request this cell cannot grant; may start a push of its vehicle.
  ReserveReply refuse_ranked(Direction from, const ReserveRequest& r);
  ReserveReply refusal_for(Direction from, const ReserveRequest& r);
  // refusal_for's steps: a refusal that pushes nobody (none: go on to push), and
  // the push itself (the vehicle here inherits the asker's rank and makes way).
  std::optional<ReserveReply> refusal_without_push(Direction from, const ReserveRequest& r, ReserveReply a);
  ReserveReply stuck(const ReserveReply& a, const std::vector<CellId>& searched);
  void inherit(Direction from, const ReserveRequest& r);
  bool claimed_against(VehicleId v, const std::optional<Priority>& p) const;
  void note_claimant(VehicleId v);
  // The next port for the vehicle on this cell towards `goal` (none: any, by the
  // bay distance for a search), nearest first, skipping ports found stuck and the
  // searched cells; none when every one was tried.
  std::optional<Direction> ranked_port(const std::optional<CellId>& goal, BaySearch seek, bool moving_away,
                                       const std::optional<CellId>& own_bay);
  bool keeps_head(const std::vector<CellId>& searched) const;
  // ranked_port's order of a port (lower first; none: not a way).
  std::optional<std::uint16_t> port_key(Direction p, const std::optional<CellId>& goal, BaySearch seek,
                                        bool moving_away, const std::optional<CellId>& own_bay,
                                        const std::vector<CellId>& searched) const;
  void enquire_ranked(const VehicleAsk& ask, bool moving_away);
  void take_backtrack(Direction from, const ReserveReply& reply);
  void note_refusal(Direction from, const ReserveReply& reply);
  std::vector<CellId> search_for_request() const;

  CellEnvironment& env_;
  const CellConfig& config_;
  CellRouting& routing_;
  BayBooking& booking_;

  std::optional<Hold> hold_;
  std::optional<Ahead> ahead_;
  std::uint32_t occupant_seq_ = 0;       // the newest ask heard from the vehicle on the floor
  std::uint32_t occupant_refusals_ = 0;  // refusals since its last move
  bool occupant_yields_ = true;          // the last refusal came from a vehicle it yields to
  bool occupant_parked_ = false;         // told it is at its goal, and has asked nothing since
  std::optional<SimTime> clear_since_;   // the floor went clear under an arrived vehicle
  SimTime quiet_until_{0};               // after a reboot: grant nothing before this
  SimTime armed_at_ = SimTime::max();    // earliest reservation timer set

  // The inheritance rule's state for the vehicle on this cell.
  struct Inherited {
    Priority priority;                    // the rank taken from the vehicle it makes way for
    Direction parent = Direction::North;  // the side that vehicle asked from
    std::vector<CellId> searched;         // the search it is part of, this cell included
    SimTime until{0};                     // lapses unless the parent asks again by then
    bool stuck = false;                   // no way out: the parent hears so at its next ask
  };
  struct Claim {  // this cell is kept for a higher vehicle it clears the way for
    Priority priority;
    VehicleId vehicle;
    SimTime until{0};
  };
  std::optional<Priority> occupant_priority_;  // the vehicle's own rank, from its asks
  std::optional<Inherited> inherited_;
  std::optional<Claim> claim_;
  std::optional<Direction> head_;  // the port the vehicle's requests go to until it is clear or stuck
  std::uint8_t head_busy_ = 0;     // plain refusals from it in a row
  DirectionSet tried_;             // ports found stuck in the vehicle's current search
  std::vector<CellId> searched_;   // and the cells they reported searched
};

}  // namespace afada
