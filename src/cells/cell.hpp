// A cell agent: a computing unit that sees only its own state and the messages of
// its four adjacent cells. It runs Algorithm 1 (routing) and connection detection
// on its own timers, out of phase with every other cell.
#pragma once

#include <array>
#include <optional>
#include <variant>
#include <vector>

#include "cells/connection_detector.hpp"
#include "cells/reservation.hpp"
#include "cells/routing_table.hpp"
#include "core/channel.hpp"
#include "core/sim_time.hpp"

namespace afada {

struct HeartbeatMessage {};
struct RoutingMessage {
  SnapshotPtr table;  // dist_j at the time of the broadcast
  // The sender's distance to the nearest vacant parking bay (>= D: none known): a
  // second, one-key distance vector over the same rounds (parking search).
  std::uint16_t bay_dist = 0xFFFF;
};
using CellMessage = std::variant<HeartbeatMessage, RoutingMessage, ReserveRequest, ReserveReply, ReleaseMessage,
                                 BookRequest, BookReply, BayFreed>;
MessageKind message_kind(const CellMessage& m);

// Wire size of a message, for byte counts: an 8-byte header (kind, sender id,
// length), then 6 bytes per routing entry (4-byte id, 2-byte distance), or the
// reservation fields at their natural widths.
std::size_t wire_bytes(const CellMessage& m);
std::size_t wire_bytes(const VehicleAsk& m);
std::size_t wire_bytes(const Instruction& m);

enum class TimerKind : std::uint8_t { RoutingRound, Heartbeat, HeartbeatTimeout, Reservation };

// What a cell may do to the world outside it; implemented by the physical floor.
class CellEnvironment {
 public:
  virtual ~CellEnvironment() = default;
  virtual SimTime now() const = 0;
  // Sends one message to the neighbours on `ports` (each copy meets its own fate).
  virtual void broadcast(CellId from, DirectionSet ports, CellMessage message) = 0;
  virtual void set_timer(CellId owner, SimTime at, TimerKind kind) = 0;
  // Algorithm 1, lines 3-8: `table` rebuilt from `inputs` (RoutingTable::recompute),
  // now or later, but before anything reads it again (cells/recompute_pipeline.hpp).
  virtual void recompute_table(CellId cell, RoutingTable& table, PortInputs inputs) = 0;
  // Observation hook for monitors (not part of the protocol): dist or next changed.
  virtual void table_changed(CellId cell) = 0;

  // The reservation protocol's view of the world.
  virtual void send_to_vehicle(CellId from, VehicleId to, const Instruction& instruction) = 0;
  // The floor sensor: whether any vehicle body is on the cell now.
  virtual bool floor_covered(CellId cell) const = 0;
  virtual Rng& protocol_rng() = 0;
  virtual ReservationCounters& reservation_counters() = 0;
};

struct CellConfig {
  CellId id;
  // may_route_via[p]: a vehicle may move from this cell to its neighbour at port p,
  // so that neighbour's table is an input of Algorithm 1 (one-way cells, bays).
  std::array<bool, kPortCount> may_route_via{};
  std::uint32_t key_count = 0;
  std::uint16_t max_diameter = 0;         // D of Algorithm 1
  bool is_bay = false;                    // this cell is a parking bay
  bool is_exit = false;                   // vehicles leave the system from this cell
  std::array<bool, kPortCount> bay_at{};  // the neighbour at port p is one
  // The cell wired to port p, if any (a link knows what it is plugged into); the
  // inheritance rule names searched cells by id.
  std::array<std::optional<CellId>, kPortCount> neighbour_at{};
  std::array<bool, kPortCount> exit_at{};  // the neighbour at port p is a way out of the system
  SimDuration routing_period{2'000'000};
  SimDuration routing_phase{0};  // offset of this cell's rounds in [0, period)
  SimDuration heartbeat_period{3'000'000};
  SimDuration heartbeat_phase{0};
  SimDuration heartbeat_timeout{10'000'000};
  // Suspicion (cells/connection_detector.hpp): a neighbour silent this long, or that
  // left a reservation unanswered, is routed around at once; 0: off (the paper's).
  SimDuration suspect_after{0};
  ReservationParams reservation;
};

enum class RecoveryState { Keep, Empty, Corrupt };

class Cell {
 public:
  Cell(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace);

  // Starts the periodic timers at this cell's next phase-aligned instants.
  void start();
  void on_timer(TimerKind kind);
  void on_message(Direction from, const CellMessage& message);
  void on_physical_connect(Direction port);
  void on_physical_disconnect(Direction port);
  // The vehicle link: a message from the vehicle on this cell (or waiting to enter).
  void on_vehicle(const VehicleAsk& ask);
  // The floor sensor changed (a vehicle body came onto the floor or left it).
  void on_floor_changed();
  // A cell that comes back (recovers, or is plugged in again at run time) may have
  // promised its floor in an earlier life: it grants nothing for the longest lease.
  void forget_promises();

  // Memory corruption: garbage tables, garbage copies of the neighbours' tables, and
  // a detector that believes every plugged-in neighbour is up.
  void corrupt(Rng& rng);
  // Reboot after a crash, keeping the state `what` says (keep: its own tables;
  // empty: nothing; corrupt: garbage); call start() after.
  void recover(RecoveryState what, Rng& rng);

  CellId id() const { return config_.id; }
  // Asks the memory for the members every timer and message touches (the first
  // lines of the object, see the member order below).
  void prefetch() const {
    const char* p = reinterpret_cast<const char*>(this);
    for (int line = 0; line < 4; ++line) __builtin_prefetch(p + 64 * line);
  }
  const RoutingTable& routing() const { return table_; }
  const ConnectionDetector& connections() const { return detector_; }
  // Its distance to the nearest vacant bay, as it will next tell its neighbours
  // (>= D: none known). A bay says 0 while vacant and unpromised, else D: bays never
  // lead to bays, so the distance only runs through aisles.
  std::uint16_t bay_distance() const { return bay_dist_; }
  // The vehicle this cell is promised to or holds, if any (for tests and pictures).
  std::optional<VehicleId> reserved_for() const {
    return hold_ ? std::optional<VehicleId>(hold_->vehicle) : std::nullopt;
  }

 private:
  // Reservation state (cell_reservation.cpp). A cell acts for one vehicle at a
  // time: the one it is promised to or that stands on it.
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
  };
  void on_reserve_request(Direction from, const ReserveRequest& r);
  void on_reserve_reply(Direction from, const ReserveReply& r);
  void on_release(const ReleaseMessage& r);
  void admit(const VehicleAsk& ask);
  std::optional<CellId> nearest_goal(const std::vector<CellId>& goals) const;
  // `r` brings the inheritance rule's fields (priority, searched); the rest is set here.
  void send_request(const VehicleAsk& ask, CellId goal, Direction port, int horizon, bool detour,
                    ReserveRequest r = {});
  void enquire(const VehicleAsk& ask);
  void make_way(const VehicleAsk& ask);
  void resolve_ahead(const ReserveReply& reply);
  void answer_occupant();
  // The port to ask, and whether it is a detour (not next_i[g]).
  std::optional<std::pair<Direction, bool>> choose_port(CellId goal);
  bool free_for(VehicleId v, std::uint32_t seq) const;
  void take_hold(const Hold& h);
  void free_hold();
  void reservation_check();
  void arm(SimTime at);
  void instruct(const Instruction& i) { env_.send_to_vehicle(id(), hold_->vehicle, i); }
  std::uint16_t neighbour_dist(Direction port, CellId goal) const;

  // The inheritance rule (cell_inheritance.cpp).
  bool inherit_rule() const { return config_.reservation.tie_break == ReservationParams::TieBreak::Inherit; }
  Priority occupant_rank() const;
  // The answer to a request this cell cannot grant; may start a push of its vehicle.
  ReserveReply refuse_ranked(Direction from, const ReserveRequest& r);
  ReserveReply refusal_for(Direction from, const ReserveRequest& r);
  bool claimed_against(VehicleId v, const std::optional<Priority>& p) const;
  void note_claimant(VehicleId v);
  // The next port for the vehicle on this cell towards `goal` (none: any, by the
  // bay distance for a search), nearest first, skipping ports found stuck and the
  // searched cells; none when every one was tried.
  std::optional<Direction> ranked_port(const std::optional<CellId>& goal, BaySearch seek, bool moving_away,
                                       const std::optional<CellId>& own_bay);
  void enquire_ranked(const VehicleAsk& ask, bool moving_away);
  void take_backtrack(Direction from, const ReserveReply& reply);
  void note_refusal(Direction from, const ReserveReply& reply);
  std::vector<CellId> search_for_request() const;

  // Bay booking (cell_booking.cpp).
  // At an entry: true when the vehicle may come in now (a bay is booked for it,
  // then in `bay`); otherwise a booking is started or under way.
  bool booked_entry(const VehicleAsk& ask, std::optional<CellId>& bay);
  void on_book_request(Direction from, const BookRequest& r);
  void on_book_reply(const BookReply& r);
  void on_bay_freed(BayFreed f);
  void pass_back(BookReply reply);
  bool booked_against(VehicleId v) const;
  std::optional<Direction> down_bay_gradient(std::optional<Direction> except);

  void routing_round();
  // Algorithm 1, lines 3-8, from the usable ports' latest tables, when they or the
  // ports changed since the last recompute.
  void recompute_if_changed();
  // Evidence that the neighbour at `port` is gone (an unanswered reservation):
  // with suspicion on, it is routed around from now on, until it is heard again.
  void suspect_neighbour(Direction port);
  // With suspicion on, a change of the inputs between rounds (a neighbour suspected
  // or heard again, a new table received) is recomputed at once, and a changed
  // table is told to the neighbours at once (a triggered update): a route that went
  // bad is replaced within message delays, not rounds, so no transient loop lasts
  // as long as a move.
  void reroute_now();
  bool vacant_bay() const;
  void recompute_bay_dist();
  void seek_bay(const VehicleAsk& ask);
  void tell_wait(std::uint32_t seq, bool unreachable);
  void heartbeat_round();
  void timeout_check();
  void corrupt_neighbour_copies(Rng& rng);
  DirectionSet ports_where(bool (ConnectionDetector::*is)(Direction) const) const;
  SimTime next_aligned(SimDuration phase, SimDuration period) const;

  // The members every timer and message touches come first (see prefetch()), then
  // the table (a recompute on the pipeline's side thread writes it while this
  // thread delivers messages to the cell: apart, they share no cache line).
  CellEnvironment& env_;
  PortInputs latest_{};                                 // the latest table received on each port
  std::array<std::uint16_t, kPortCount> latest_bay_{};  // and the latest bay distance (D until heard)
  std::uint16_t bay_dist_ = 0;
  // Whether a round must recompute: a port's latest table was replaced (or
  // dropped) since the last recompute, or the table was reset; and the ports
  // whose tables that recompute used.
  bool inputs_changed_ = true;
  DirectionSet input_ports_;
  ConnectionDetector detector_;
  CellConfig config_;  // the fields read at every event first
  TableWorkspace& workspace_;
  alignas(64) RoutingTable table_;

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
    Priority priority;             // the rank taken from the vehicle it makes way for
    Direction parent = Direction::North;  // the side that vehicle asked from
    std::vector<CellId> searched;  // the search it is part of, this cell included
    SimTime until{0};              // lapses unless the parent asks again by then
    bool stuck = false;            // no way out: the parent hears so at its next ask
  };
  struct Claim {  // this cell is kept for a higher vehicle it clears the way for
    Priority priority;
    VehicleId vehicle;
    SimTime until{0};
  };
  std::optional<Priority> occupant_priority_;  // the vehicle's own rank, from its asks
  std::optional<VehicleAsk> occupant_ask_;     // its last ask (goals, search)
  std::optional<Inherited> inherited_;
  std::optional<Claim> claim_;
  std::optional<Direction> head_;  // the port the vehicle's requests go to until it is clear or stuck
  std::uint8_t head_busy_ = 0;     // plain refusals from it in a row
  DirectionSet tried_;             // ports found stuck in the vehicle's current search
  std::vector<CellId> searched_;   // and the cells they reported searched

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
