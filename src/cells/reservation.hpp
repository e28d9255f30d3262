// The reservation protocol of the paper's §III-B, run by every cell for the vehicle
// on it and for vehicles that want to come in, made robust to lost, duplicated and
// late messages and to crashes (docs/reservation-protocol.md).
//
// The cell i under a vehicle r asks a neighbour j (next_i[g], or after a refusal a
// random other one) to reserve itself for r; j grants when nothing is on its floor
// and it is promised to no one, and with a horizon above 1 forwards the request
// along its own next_j[g] first (multi-step), so grants come back in reverse order.
// i then tells r to move; r, on arriving at j, asks j, which releases i and either
// sends r on to the next cell it already holds or starts the next enquiry. Driving
// through (drive_through), r is told every cell the chain holds at once, tells each
// it passes that it is there, and asks only at the last.
//
// Safety rests on four rules, none of which trusts a message to arrive:
//  1. a cell is promised to at most one vehicle at a time and never while a vehicle
//     body is on its floor (the floor senses weight, as a cell physically can);
//  2. a vehicle uses a grant only before a deadline counted on its own clock from
//     the moment it asked (ReservationTiming::use_deadline), and only after seeing
//     that the cell is not failed;
//  3. a promise to a vehicle that has not arrived lapses only when its lease is
//     over (longer than any deadline, counted from the grant, which comes after the
//     ask) and the floor is clear, so a vehicle that started in time always finds
//     it still held; a promise to a vehicle that arrived ends only once the floor is
//     clear again;
//  4. a cell that reboots after a crash grants nothing for the longest lease, so
//     every promise it forgot has lapsed.
// Sequence numbers make every handler idempotent: a duplicate gets the answer the
// original got, a stale answer is dropped, and a vehicle's newer request replaces
// its older promises.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/ids.hpp"
#include "core/sim_time.hpp"

namespace afada {

// A vehicle's rank under the inheritance rule (ReservationParams::TieBreak::Inherit):
// one vehicle outranks another by level, then by the older task, then by the lower
// id, so that any two vehicles are ordered the same way by every cell. A vehicle
// keeps its rank for as long as it works on one destination: the oldest unfinished
// task is always the highest, which is what makes every task finish in the end
// (docs/reservation-protocol.md, "The inheritance rule").
struct Priority {
  // 1: has a destination left, 0: none (resting at its last one, free to be
  // moved). Vehicles send 0 or 1; a higher level outranks whatever the age.
  std::uint8_t level = 0;
  std::int64_t since_us = 0;  // when the vehicle was given the destination it heads for
  std::uint32_t vehicle = 0;
};
// Whether a ranks above b.
bool outranks(const Priority& a, const Priority& b);

// Cell to cell: "reserve yourself (and, if depth < horizon, the cells after you on
// the way to goal) for vehicle r's request seq".
struct ReserveRequest {
  VehicleId vehicle;
  std::uint32_t seq = 0;
  CellId goal;
  std::uint8_t depth = 1;        // the receiver's place in the chain: 1 = next to the vehicle
  std::uint8_t horizon = 1;      // the most cells one request may reserve
  SimDuration budget{0};         // the receiver must answer within this
  SimDuration hop_allowance{0};  // one hop's share: a forwarder passes on budget - 2 x this
  // Inheritance rule: the rank the request is made with (the vehicle's own, or one
  // it inherited from a vehicle it makes way for), and the cells already searched
  // for that vehicle's way out (the chain of pushes behind it, and the dead ends
  // found): the receiver is never pushed back into them.
  std::optional<Priority> priority;
  std::vector<CellId> searched;
};
// The answer: how many cells, from the receiver of the request on, are now held for
// the request (0 = refused).
struct ReserveReply {
  VehicleId vehicle;
  std::uint32_t seq = 0;
  std::uint8_t granted = 0;
  // With a refusal: the vehicle the refusing cell holds, and whether it is parked
  // (reached its destination and asks nothing), so the asker knows whom it meets.
  std::optional<VehicleId> blocker{};
  bool blocker_parked = false;
  // Inheritance rule, with a refusal: why. Busy: the cell is promised or its vehicle
  // ranks at least as high (ask again); Clearing: its vehicle is moving out of the
  // way for this request (ask again soon); Stuck: its vehicle has no way out that
  // was not searched (do not ask this cell again in this search), and `searched`
  // says which cells the search behind it has visited.
  enum class Refusal : std::uint8_t { Busy, Clearing, Stuck } refusal = Refusal::Busy;
  std::vector<CellId> searched{};
  // Drive-through (ReservationParams::drive_through), with a grant of more than one
  // cell: the ports of the cells held beyond the receiver, in order (granted - 1).
  std::vector<Direction> onward{};
};
// "vehicle r has arrived on me: you are free" (paper, step 7).
struct ReleaseMessage {
  VehicleId vehicle;
};

// Parking with booking (ReservationParams::book_bays): an entry lets a vehicle that
// looks for a bay in only once a vacant bay is kept for it. Cell to cell, down the
// distance to the nearest vacant bay: "find vehicle r a vacant bay and keep it for
// it"; `back` collects the ports the answer retraces.
struct BookRequest {
  VehicleId vehicle;
  std::uint32_t seq = 0;
  std::vector<Direction> back{};
};
// The answer, passed back hop by hop: the bay kept (none: the bay the gradient led
// to was taken meanwhile).
struct BookReply {
  VehicleId vehicle;
  std::uint32_t seq = 0;
  std::optional<CellId> bay{};
  std::vector<Direction> back{};
};

// Booking: a car that leaves the system says which bay it had; its exit cell sends
// this along the routing tables (next_i[bay], hop by hop) so that the bay is let
// again only once its last car is out: the cars inside never outnumber the bays.
struct BayFreed {
  CellId bay;
  std::uint16_t hops = 0;
};

// Vehicle to the cell it stands on (or, from outside, to the entry cell it waits at).
enum class BaySearch : std::uint8_t { None, Greedy, Gradient };

struct VehicleAsk {
  VehicleId vehicle;
  std::uint32_t seq = 0;
  std::vector<CellId> goals;                // the next destination, or every one left when their order is free
  std::uint32_t chain = 0;                  // the request under which the vehicle holds cells ahead (0 = none)
  bool outside = false;                     // asks to enter the system onto this cell
  bool leaving = false;                     // leaves the system from this cell now: no answer expected
  bool notice_only = false;                 // "I am here" (step 7) without asking anything yet
  bool make_way = false;                    // asked to step aside (parked, or waiting)
  std::optional<Direction> make_way_avoid;  // ...but not to this side (where the asker is)
  // Parking: instead of `goals`, any vacant bay. Greedy (the paper's §VI-B-2): take
  // an adjacent vacant bay, else follow the aisle; gradient: go down the cells'
  // distance to the nearest vacant bay (Cell::bay_distance).
  BaySearch seek = BaySearch::None;
  std::optional<Priority> priority;  // its rank, for the inheritance rule
  std::optional<CellId> bay;         // leaving, with booking: the bay it had
};

// Cell to vehicle.
struct Instruction {
  enum class Kind : std::uint8_t {
    Move,     // start moving to the neighbour at `port`
    Wait,     // ask again later (`blocked`: the neighbour that refused, if any)
    AtGoal,   // this cell is `goal`
    Enter,    // come in onto this cell (answer to an outside ask)
    MakeWay,  // to a parked or waiting vehicle: someone needs this cell, step aside (not towards `blocked`)
  };
  Kind kind = Kind::Wait;
  std::uint32_t seq = 0;  // the ask this answers
  Direction port = Direction::North;
  std::uint32_t chain = 0;  // Move/Enter: the request that holds the cell
  std::uint8_t depth = 1;   // Move/Enter: the cell's place in that request's chain
  CellId goal;              // AtGoal
  std::optional<Direction> blocked;
  bool unreachable = false;  // Wait: no route to any goal from here
  bool detour = false;       // Move: not next_i[g] but a random choice after a refusal
  bool soon = false;         // Wait: the way is being cleared, ask again soon
  std::optional<CellId> bay; // Enter: the bay kept for it (booking), its destination
  // Move, drive-through (ReservationParams::drive_through): the ports of the cells
  // held beyond `port` under `chain`, in order; the vehicle may drive on through
  // them without stopping (docs/reservation-protocol.md, "Driving through").
  std::vector<Direction> onward{};
};

// Timing the cells and vehicles agree on (configuration, like the routing period).
struct ReservationTiming {
  double use_window_s = 1.0;     // a vehicle starts its first move within this of asking
  double move_time_max_s = 1.0;  // the world's longest move between two cell centres
  double hop_s = 0.5;            // at a held cell, the time to get the next instruction
  double margin_s = 0.1;

  // A vehicle may start the move into the depth-d cell of request seq until
  // (ask time + use_deadline(d)), on its own clock.
  SimDuration use_deadline(int depth) const;
  // How long a cell keeps an unused promise at depth d: the deadline, plus one move
  // (the body reaches the floor), plus the margin.
  SimDuration lease(int depth) const;
};

struct ReservationParams {
  int horizon = 1;  // 1 = single-step reservation (the paper's steps 1-8); > 1 = multi-step
  ReservationTiming timing;
  // How long the vehicle's cell waits for an answer; a chain of h cells shares it,
  // 1/(2h) of it per hop each way, so it must exceed 2 h x the link's delay.
  double reply_timeout_s = 0.5;
  // After a refusal, the next request goes with this probability to a random other
  // neighbour that has a route to the goal (the paper's random choice), else to
  // next_i[g] again.
  double random_choice = 0.5;
  // Who takes that random choice when two vehicles meet: both (random, the paper's
  // rule), or only the one of lower rank (priority: the higher vehicle id yields,
  // and everyone yields to a parked vehicle), so that two vehicles never both back off.
  // Inherit (the default): no random choice; priority inheritance and backtracking run by the
  // cells (Causal-PIBT, docs/reservation-protocol.md, "The inheritance rule"): a vehicle asked for
  // its cell by a higher-ranked one takes that rank and moves out of the way,
  // pushing others in turn, onto cells not yet searched; a push with no way out is
  // reported back so the asker tries another way.
  enum class TieBreak { Random, Priority, Inherit } tie_break = TieBreak::Inherit;
  // Under priority, a cell that refuses a higher-ranked vehicle asks its own vehicle,
  // if that one is waiting too, to step aside (as a parked vehicle always is).
  bool push = true;
  double release_fallback_s = 1.0;  // a cell left without a release frees itself after this
  // Inheritance rule: how long a cell whose vehicle makes way stays kept for the
  // higher vehicle it clears for (no lower one is granted it meanwhile), and how
  // long its vehicle keeps the inherited rank; both are renewed by every request
  // of that vehicle.
  double inherit_s = 2.0;
  // Parking: an entry admits a vehicle that looks for a bay only with a vacant bay
  // booked for it (BookRequest; on by default, as it goes with the inheritance rule), which then keeps itself for that vehicle for at
  // most booking_lease_s; the vehicle drives to it as to a destination.
  bool book_bays = true;
  double booking_lease_s = 1800.0;
  // A bay whose car has left it is let again when that car is out of the system
  // (BayFreed), or after this long without word of it.
  double bay_release_wait_s = 600.0;
  // Multi-step: a grant names the cells it holds beyond the first, so that the
  // vehicle drives through them without stopping at each (it still tells each cell
  // it passes that it is there). Off: the paper's stop at every cell. Scenarios
  // with `reservation: multi` have it on unless they say `drive_through: false`.
  bool drive_through = false;
  // The horizon, and with it drive_through's default: on for multi-step.
  void set_horizon(int h) {
    horizon = h;
    drive_through = h > 1;
  }
  // Test only: grant every request, as a broken protocol would (the safety monitor
  // must then catch the collisions).
  bool grant_always = false;
};

// "random", "priority", "inherit": the rule's name in scenarios and reports.
const char* tie_break_name(ReservationParams::TieBreak t);

// What the cells did, summed over the run.
struct ReservationCounters {
  std::uint64_t requests = 0;           // enquiries started by the vehicle's cell
  std::uint64_t grants = 0;             // promises made (each cell of a chain counts)
  std::uint64_t refusals = 0;           // requests answered 0
  std::uint64_t reply_timeouts = 0;     // answers that never came (lost or late)
  std::uint64_t lease_expiries = 0;     // promises that lapsed unused
  std::uint64_t superseded = 0;         // promises replaced by a newer request of the same vehicle
  std::uint64_t release_fallbacks = 0;  // cells freed without the release message
  std::uint64_t quiet_refusals = 0;     // refusals during the quiet period after a reboot
  std::uint64_t stale_asks = 0;         // asks from a vehicle that had moved on, ignored
  std::uint64_t inheritances = 0;       // inheritance rule: vehicles that took a higher rank to make way
  std::uint64_t backtracks = 0;         // inheritance rule: pushes answered "no way out here"
};

}  // namespace afada
