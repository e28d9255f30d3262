#include "vehicles/guided_vehicle.hpp"

#include <algorithm>
#include <stdexcept>

namespace afada {

GuidedVehicle::GuidedVehicle(VehicleId id, World& world, VehicleLink& link, EventQueue& queue, Sight sight,
                             std::vector<CellId> destinations, const GuidedVehicleParams& params, std::uint64_t seed)
    : id_(id),
      world_(world),
      link_(link),
      queue_(queue),
      sight_(std::move(sight)),
      destinations_(std::move(destinations)),
      params_(params),
      rng_(seed, StreamPurpose::Vehicle, id.value),
      seeking_(params.seek != BaySearch::None) {
  link_.attach_vehicle(id_, *this, std::nullopt);
}

void GuidedVehicle::place(Position at) {
  if (phase_ != Phase::NotYet) throw std::logic_error("GuidedVehicle::place: already started");
  world_.enter(id_, at);
  entered_at_ = progress_at_ = task_since_ = queue_.now();
  phase_ = Phase::Resting;
  ask();
}

void GuidedVehicle::arrive_outside(Position entry) {
  if (phase_ != Phase::NotYet) throw std::logic_error("GuidedVehicle::arrive_outside: already started");
  entry_ = entry;
  link_.set_entry(id_, entry);
  phase_ = Phase::Outside;
  progress_at_ = queue_.now();  // arriving counts: a vehicle never let in shows as making no progress
  ask();
}

void GuidedVehicle::ask(bool make_way, std::optional<Direction> avoid) {
  ++seq_;
  ++generation_;
  asked_at_ = queue_.now();
  awaiting_ = true;
  asked_make_way_ = make_way;
  VehicleAsk a;
  a.vehicle = id_;
  a.seq = seq_;
  a.outside = phase_ == Phase::Outside;
  a.chain = chain_;
  a.make_way = make_way;
  a.make_way_avoid = avoid;
  if (seeking_ && booked_bay_) {
    a.goals = {*booked_bay_};
  } else if (seeking_ && !make_way) {
    a.seek = params_.seek;
  } else if (params_.any_order || params_.any_one) {
    a.goals = destinations_;
  } else if (!destinations_.empty()) {
    a.goals = {destinations_.front()};
  }
  if (params_.ranked) {
    a.priority = rank();
    if (seeking_ && !booked_bay_) a.seek = params_.seek;  // making way, it still looks for a bay
    // On its way out, the bay it left: a pocket to step back into when it makes way.
    if (bay_ && unparked_time_) a.bay = bay_;
  }
  ++stats_.asks;
  link_.send_from_vehicle(id_, a);
  queue_.schedule_at(queue_.now() + from_seconds(params_.ask_timeout_s), *this, AskTimeout, generation_);
}

void GuidedVehicle::retry_later(bool stepped_aside) {
  // A vehicle that stepped aside waits longer than any waiting one can (at most
  // 1.5 x retry_wait), so the one it made way for passes first.
  pause(params_.retry_wait_s * (stepped_aside ? rng_.uniform(1.6, 2.6) : rng_.uniform(0.5, 1.5)));
}

void GuidedVehicle::pause(double seconds) {
  ++generation_;
  queue_.schedule_at(queue_.now() + from_seconds(seconds), *this, Retry, generation_);
}

void GuidedVehicle::on_event(std::uint64_t kind, std::uint64_t generation) {
  if (generation != generation_) return;  // overtaken by a later answer or ask
  if (kind == AskTimeout) {
    if (!awaiting_) return;
    ++stats_.ask_timeouts;
  }
  if (phase_ == Phase::Resting || phase_ == Phase::Outside) ask();
}

void GuidedVehicle::on_instruction(const Instruction& i) {
  if (i.kind == Instruction::Kind::MakeWay) {
    if (dwelling(queue_.now())) return;  // parked for its dwell time: it stays (a bay is nobody's way through)
    // Someone needs its cell: step aside. A parked vehicle comes back later; one
    // that was waiting (between asks, not while one is open) goes on from there.
    if (phase_ == Phase::Finished && parked_at_) {
      destinations_ = {*parked_at_};
      phase_ = Phase::Resting;
      done_at_.reset();  // done again when it is back
    } else if (phase_ != Phase::Resting || (awaiting_ && (!params_.ranked || asked_make_way_))) {
      return;
    }
    ++stats_.made_way;
    ask(true, i.blocked);
    return;
  }
  if (!awaiting_ || i.seq != seq_) {
    ++stats_.stale_answers;
    return;
  }
  awaiting_ = false;
  ++generation_;  // the ask's timeout is void
  switch (i.kind) {
    case Instruction::Kind::Move:
      if (phase_ == Phase::Resting) handle_move(i);
      break;
    case Instruction::Kind::Enter:
      if (phase_ == Phase::Outside) handle_enter(i);
      break;
    case Instruction::Kind::Wait:
      ++stats_.waits;
      // A wait that names no blocker (a failed attempt to step aside, say) leaves
      // what the vehicle waits for as it was.
      if (i.blocked || i.unreachable) waiting_for(i.blocked);
      if (i.unreachable && seeking_ && phase_ == Phase::Resting) {
        // No bay and no way on (the end of a dead-end aisle, say): it gives up the
        // search and heads for its destinations (a lot's exits) unserved.
        seeking_ = false;
        ++stats_.gave_up;
        ask();
        return;
      }
      if (i.soon) {
        // The cell ahead is being cleared for it: ask again shortly.
        pause(params_.retry_wait_s * rng_.uniform(0.2, 0.4));
      } else {
        retry_later();
      }
      break;
    case Instruction::Kind::AtGoal: reached(i.goal); break;
    case Instruction::Kind::MakeWay: break;  // handled above
  }
}

void GuidedVehicle::handle_move(const Instruction& i) {
  // The ask time the grant's deadline counts from: this ask's, or the chain's.
  std::optional<SimTime> asked;
  if (i.chain == seq_) asked = asked_at_;
  if (chain_ != 0 && i.chain == chain_) asked = chain_asked_at_;
  if (!asked || queue_.now() > *asked + params_.timing.use_deadline(i.depth)) {
    ++stats_.missed_deadlines;  // the cell's promise may have lapsed: do not go
    chain_ = 0;
    ask();
    return;
  }
  if (!sight_(id_, std::optional<Direction>(i.port))) {
    ++stats_.seen_failed;
    chain_ = 0;
    waiting_for(i.port);
    retry_later();
    return;
  }
  chain_ = i.chain;
  chain_asked_at_ = *asked;
  detour_ = i.detour;
  waiting_for(std::nullopt);
  phase_ = Phase::Moving;
  ++steps_;
  if (bay_ && !unparked_time_) unparked_time_ = queue_.now();
  if (params_.drive_through && !i.detour && !i.onward.empty()) {
    // Every cell of the chain is held for this request until after the vehicle
    // could have started into it (rules 2 and 3: with moves no longer than the
    // world's longest, it starts into each before its deadline), so it commits to
    // them all now; arrived() checks each deadline all the same.
    through_ = i.onward;
    through_depth_ = i.depth;
    world_.start_move_through(id_, i.port, through_);
    return;
  }
  world_.start_move(id_, i.port);
}

void GuidedVehicle::handle_enter(const Instruction& i) {
  if (i.chain != seq_ || queue_.now() > asked_at_ + params_.timing.use_deadline(1)) {
    ++stats_.missed_deadlines;
    ask();
    return;
  }
  if (!sight_(id_, std::nullopt)) {  // the entry cell failed since it said yes
    ++stats_.seen_failed;
    retry_later();
    return;
  }
  world_.enter(id_, *entry_);
  entered_at_ = progress_at_ = task_since_ = queue_.now();
  if (i.bay && seeking_) booked_bay_ = i.bay;
  phase_ = Phase::Resting;
  chain_ = i.chain;
  chain_asked_at_ = asked_at_;
  ask();
}

// "I am here" (step 7) without asking anything: the cell behind is released, and
// under the inheritance rule the cell here learns the vehicle's rank.
void GuidedVehicle::notice_here() {
  VehicleAsk notice;
  notice.vehicle = id_;
  notice.seq = seq_;
  notice.chain = chain_;
  notice.notice_only = true;
  if (params_.ranked) notice.priority = rank();
  link_.send_from_vehicle(id_, notice);
}

void GuidedVehicle::arrived() {
  if (phase_ != Phase::Moving) return;
  if (!through_.empty()) {
    // Driving through: "I am here" (step 7, so the cell behind is released; with
    // its rank, so the cell judges it as it would its ask), and on at once into the
    // next cell the chain holds, if still before that cell's deadline (rule 2).
    const Direction next = through_.front();
    through_.erase(through_.begin());
    ++through_depth_;
    notice_here();
    if (queue_.now() > chain_asked_at_ + params_.timing.use_deadline(through_depth_)) {
      // A world slower than its longest move: the promise ahead may have lapsed.
      // A world with momentum cannot stop here (SumoWorld reports it as an error).
      ++stats_.missed_deadlines;
      through_.clear();
      chain_ = 0;
      phase_ = Phase::Resting;
      ask();
      return;
    }
    ++steps_;
    world_.start_move(id_, next);
    return;
  }
  phase_ = Phase::Resting;
  if (detour_) {
    // Stepped aside: say so (the cell left behind is released), then give the
    // vehicle it made way for time to pass before asking.
    detour_ = false;
    chain_ = 0;
    notice_here();
    retry_later(true);
    return;
  }
  ask();
}

void GuidedVehicle::reached(CellId goal) {
  chain_ = 0;
  waiting_for(std::nullopt);
  progress_at_ = queue_.now();
  if (seeking_) {  // parked in a bay: stays dwell_s, then on to its destinations
    seeking_ = false;
    bay_ = goal;
    parked_time_ = queue_.now();
  } else {
    ++goals_reached_;
    if (params_.any_one) {
      destinations_.clear();
    } else {
      const auto it = std::find(destinations_.begin(), destinations_.end(), goal);
      if (it != destinations_.end()) destinations_.erase(it);
    }
    if (destinations_.empty() && next_goal_) {
      if (const std::optional<CellId> next = next_goal_(id_, goal)) destinations_.push_back(*next);
    }
  }
  // The next task begins after the stay: a new destination ranks as a new task
  // (the youngest), as PIBT resets an agent's priority at each goal.
  task_since_ = queue_.now() + from_seconds(params_.dwell_s);
  if (!destinations_.empty()) {
    if (params_.dwell_s > 0.0) {
      dwell_until_ = queue_.now() + from_seconds(params_.dwell_s);
      pause(params_.dwell_s);
    } else {
      ask();
    }
    return;
  }
  phase_ = Phase::Finished;
  done_at_ = queue_.now();
  parked_at_ = goal;
  if (params_.leave_at_end) {
    VehicleAsk a;
    a.vehicle = id_;
    a.seq = ++seq_;
    a.leaving = true;
    if (params_.ranked && bay_) a.bay = bay_;
    link_.send_from_vehicle(id_, a);
    world_.leave(id_);
    phase_ = Phase::Left;
  }
}

Priority GuidedVehicle::rank() const {
  Priority p;
  p.vehicle = id_.value;
  p.since_us = task_since_.count();
  // Every vehicle with work left ranks by the age of its task alone: a car on its
  // way out gets no precedence over one looking for a bay, which it would keep
  // pushing away from its bay for as long as others leave.
  p.level = phase_ == Phase::Finished || (destinations_.empty() && !seeking_) ? 0 : 1;
  return p;
}

void GuidedVehicle::waiting_for(std::optional<Direction> d) {
  if (wait_observer_) wait_observer_(id_, d);
}

}  // namespace afada
