// The AFADA vehicle: it carries no map, knows no position and plans nothing. It
// knows its destinations (cell ids, in order or in any order) and talks only to
// the cell under it: "how do I get to g?", then "move to your neighbour at port
// p", "wait", or "you are at g". On arriving it asks the new cell, which so learns
// it is there (step 7 of the paper's protocol). The cell side is reached over the
// vehicle link (cells/vehicle_link.hpp): the floor in a run, a fake in
// tests/test_guided_vehicle.cpp.
//
// Its part in the protocol's safety (cells/reservation.hpp, rules 2): it starts a
// move only on an instruction answering its newest ask (or, driving through, on the
// one that granted the whole drive), only before the deadline of the cell's place
// in the chain, counted on its own clock from when it asked, and only into a cell
// it sees is not failed (entering from outside too; driving through, the cells
// beyond the first are not in sight, so drive-through is only for floors whose
// cells do not fail). Every other answer it drops. Any ask left unanswered for
// ask_timeout is replaced by a new one (a new sequence number).
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "cells/reservation.hpp"
#include "cells/vehicle_link.hpp"
#include "core/event_queue.hpp"
#include "core/rng.hpp"
#include "worlds/world.hpp"

namespace afada {

struct GuidedVehicleParams {
  ReservationTiming timing;    // the same as the cells'
  double ask_timeout_s = 0.8;  // an ask with no answer by then is replaced
  double retry_wait_s = 1.0;  // after "wait": a random pause, uniform in [0.5, 1.5] x this; [1.6, 2.6] x after a detour
  bool any_order = false;     // destinations may be visited in any order (the cells pick the nearest)
  bool leave_at_end = false;  // leaves the system at its last destination
  double dwell_s = 0.0;       // stays this long at each destination before going on
  // Parking: before its destinations, the vehicle looks for any vacant bay with the
  // cells' help (cells/reservation.hpp, BaySearch), and parks there for dwell_s.
  BaySearch seek = BaySearch::None;
  bool any_one = false;  // reaching any one of the destinations (the lot's exits, say) is enough
  // Tells the cells its rank with every ask (the inheritance rule), and answers a
  // request to make way at once, even with an ask open.
  bool ranked = false;
  // Drives through the cells a multi-step grant holds beyond the first
  // (ReservationParams::drive_through, the same as the cells'), telling each it
  // passes that it is there, and asks again only at the last.
  bool drive_through = false;
};

struct GuidedVehicleStats {
  std::uint64_t asks = 0;
  std::uint64_t ask_timeouts = 0;
  std::uint64_t waits = 0;             // "wait" answers
  std::uint64_t stale_answers = 0;     // answers to an older ask, dropped
  std::uint64_t missed_deadlines = 0;  // grants that came too late to use
  std::uint64_t seen_failed = 0;       // granted cells seen failed, not entered
  std::uint64_t made_way = 0;          // times it was asked to step aside (parked, or waiting) and tried
  std::uint64_t gave_up = 0;           // parking: searches given up (no bay, no way on)
};

class GuidedVehicle final : public VehicleEndpoint, private EventHandler {
 public:
  enum class Phase { NotYet, Outside, Resting, Moving, Finished, Left };
  // Whether the neighbour at a port (none: the entry cell it waits at, outside) is
  // there and not failed: what the vehicle sees.
  using Sight = std::function<bool(VehicleId, std::optional<Direction>)>;
  // Told when the vehicle starts or stops waiting for the neighbour at a port.
  using WaitObserver = std::function<void(VehicleId, std::optional<Direction>)>;
  // Lifelong runs: asked for a new destination each time the vehicle reaches its
  // last one (`reached`); none, and the vehicle is done there.
  using NextGoal = std::function<std::optional<CellId>(VehicleId, CellId reached)>;

  GuidedVehicle(VehicleId id, World& world, VehicleLink& link, EventQueue& queue, Sight sight,
                std::vector<CellId> destinations, const GuidedVehicleParams& params, std::uint64_t seed);

  // Stands on `at` from now (a vehicle placed at the start) and asks.
  void place(Position at);
  // Waits outside at `entry` and asks to be let in.
  void arrive_outside(Position entry);
  // The world says the vehicle's move ended (the run dispatches arrivals).
  void arrived();

  void on_instruction(const Instruction& instruction) override;
  void set_wait_observer(WaitObserver o) { wait_observer_ = std::move(o); }
  void set_next_goal(NextGoal f) { next_goal_ = std::move(f); }

  VehicleId id() const { return id_; }
  Phase phase() const { return phase_; }
  bool done() const { return phase_ == Phase::Finished || phase_ == Phase::Left; }
  std::size_t destinations_left() const { return destinations_.size(); }
  std::uint64_t steps() const { return steps_; }
  // Destinations reached (a bay found by a search is none of them).
  std::uint64_t goals_reached() const { return goals_reached_; }
  // The rank it asks with under the inheritance rule: a vehicle with work left
  // ranks by when it was given the destination it heads for, the oldest first.
  Priority rank() const;
  std::optional<SimTime> entered_at() const { return entered_at_; }
  std::optional<SimTime> done_at() const { return done_at_; }
  // When it last made progress: entered, reached a destination, or came to the end
  // of its stay there (a dwell is no lack of progress; in the future while it lasts).
  std::optional<SimTime> progress_at() const {
    if (progress_at_ && dwell_until_ && *dwell_until_ > *progress_at_) return dwell_until_;
    return progress_at_;
  }
  const GuidedVehicleStats& stats() const { return stats_; }
  // Parking: the bay it found, when it parked there, and when it set off again.
  std::optional<CellId> bay() const { return bay_; }
  std::optional<SimTime> parked_at() const { return parked_time_; }
  std::optional<SimTime> unparked_at() const { return unparked_time_; }
  // Staying at a destination for its dwell time (parked in its bay, say): no work
  // it could be doing, so neither a stall nor a lack of progress.
  bool dwelling(SimTime now) const { return dwell_until_ && now < *dwell_until_; }

 private:
  enum TimerKind : std::uint64_t { AskTimeout = 0, Retry = 1 };
  void on_event(std::uint64_t kind, std::uint64_t generation) override;
  // A new ask (new sequence number); `make_way`: to step aside, not towards `avoid`.
  void ask(bool make_way = false, std::optional<Direction> avoid = std::nullopt);
  void retry_later(bool stepped_aside = false);
  void notice_here();
  void pause(double seconds);  // then asks again (a Retry timer)
  void handle_move(const Instruction& i);
  void handle_enter(const Instruction& i);
  void reached(CellId goal);
  void waiting_for(std::optional<Direction> d);

  VehicleId id_;
  World& world_;
  VehicleLink& link_;
  EventQueue& queue_;
  Sight sight_;
  std::vector<CellId> destinations_;
  GuidedVehicleParams params_;
  Rng rng_;
  WaitObserver wait_observer_;
  NextGoal next_goal_;

  Phase phase_ = Phase::NotYet;
  std::optional<Position> entry_;
  std::uint32_t seq_ = 0;  // the newest ask
  SimTime asked_at_{0};
  bool awaiting_ = false;
  bool asked_make_way_ = false;  // the open ask is one to make way
  SimTime task_since_{0};        // when it was given the destination it heads for (its rank)
  bool detour_ = false;      // the current move steps aside: pause on arrival to let the other pass
  std::uint32_t chain_ = 0;  // the request under which it holds cells ahead
  std::vector<Direction> through_;  // drive-through: the moves it has promised to start on arriving, in order
  std::uint8_t through_depth_ = 0;  // the chain depth of the cell it is entering
  SimTime chain_asked_at_{0};
  std::optional<CellId> parked_at_;  // its last destination, where it rests when done
  bool seeking_ = false;             // looking for a bay (params_.seek)
  std::optional<CellId> bay_;
  std::optional<CellId> booked_bay_;  // the bay the entry kept for it: a destination
  std::optional<SimTime> parked_time_;
  std::optional<SimTime> unparked_time_;
  std::optional<SimTime> dwell_until_;
  std::uint64_t generation_ = 0;  // voids timers set before the latest change
  std::uint64_t steps_ = 0;
  std::uint64_t goals_reached_ = 0;
  std::optional<SimTime> entered_at_;
  std::optional<SimTime> done_at_;
  std::optional<SimTime> progress_at_;
  GuidedVehicleStats stats_;
};

}  // namespace afada
