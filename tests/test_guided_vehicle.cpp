// The guided vehicle (vehicles/guided_vehicle.hpp) against a fake cell side: the
// test plays the cell under it, reads every ask it sends and answers by hand, on a
// fake world that records the moves it starts.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "vehicles/guided_vehicle.hpp"

namespace afada {
namespace {

// The cells' end of the vehicle link: keeps the asks, delivers what the test says.
class FakeLink : public VehicleLink {
 public:
  virtual ~FakeLink() = default;
  void attach_vehicle(VehicleId /*v*/, VehicleEndpoint& endpoint, std::optional<Position> /*entry*/) override {
    endpoint_ = &endpoint;
  }
  void set_entry(VehicleId /*v*/, Position entry) override { entry_ = entry; }
  void send_from_vehicle(VehicleId /*v*/, const VehicleAsk& ask) override { asks.push_back(ask); }
  void tell(const Instruction& i) { endpoint_->on_instruction(i); }

  std::vector<VehicleAsk> asks;
  std::optional<Position> entry_;

 private:
  VehicleEndpoint* endpoint_ = nullptr;
};

// A world that starts moves and leaves the arrivals to the test.
class FakeWorld : public World {
 public:
  void enter(VehicleId /*v*/, Position at) override { at_ = at; }
  void start_move(VehicleId /*v*/, Direction d) override { moves.push_back(d); }
  void start_move_through(VehicleId v, Direction d, const std::vector<Direction>& then) override {
    through.push_back(then);
    start_move(v, d);
  }
  void leave(VehicleId /*v*/) override { left = true; }
  std::optional<VehiclePose> pose(VehicleId /*v*/) const override {
    if (!at_) return std::nullopt;
    return VehiclePose{*at_, std::nullopt};
  }
  std::vector<Direction> moves;
  std::vector<std::vector<Direction>> through;  // what each start_move_through said would follow
  std::optional<Position> at_;
  bool left = false;
};

constexpr VehicleId kId{3};
constexpr CellId kGoal{5};
constexpr CellId kBay{9};

class Guided : public ::testing::Test {
 protected:
  GuidedVehicle& make(const GuidedVehicleParams& p = {}, std::vector<CellId> destinations = {kGoal}) {
    vehicle_.emplace(kId, world_, link_, queue_, [this](VehicleId, std::optional<Direction>) { return seen_; },
                     std::move(destinations), p, 1);
    vehicle_->set_wait_observer([this](VehicleId, std::optional<Direction> d) { waits_for_.push_back(d); });
    return *vehicle_;
  }
  GuidedVehicle& placed(const GuidedVehicleParams& p = {}) {
    make(p).place(Position{0, 0});
    return *vehicle_;
  }
  const VehicleAsk& last_ask() const { return link_.asks.back(); }
  static Instruction move(std::uint32_t seq, Direction port, std::uint32_t chain, bool detour = false) {
    Instruction i;
    i.kind = Instruction::Kind::Move;
    i.seq = seq;
    i.port = port;
    i.chain = chain;
    i.detour = detour;
    return i;
  }
  static Instruction of(Instruction::Kind kind, std::uint32_t seq) {
    Instruction i;
    i.kind = kind;
    i.seq = seq;
    return i;
  }
  static Instruction at_goal(std::uint32_t seq, CellId goal) {
    Instruction i = of(Instruction::Kind::AtGoal, seq);
    i.goal = goal;
    return i;
  }
  void run_for(double seconds) { queue_.run_until(queue_.now() + from_seconds(seconds)); }
  // Placed, and granted a move east that holds the cells `onward` beyond it.
  GuidedVehicle& granted_drive(bool drive_through, std::vector<Direction> onward, bool detour = false) {
    GuidedVehicleParams p;
    p.drive_through = drive_through;
    GuidedVehicle& v = placed(p);
    Instruction i = move(1, Direction::East, 1, detour);
    i.onward = std::move(onward);
    link_.tell(i);
    return v;
  }

  EventQueue queue_;
  FakeWorld world_;
  FakeLink link_;
  bool seen_ = true;  // what the vehicle sees of the cell it would move into
  std::vector<std::optional<Direction>> waits_for_;
  std::optional<GuidedVehicle> vehicle_;
};

TEST_F(Guided, PlacedItAsksTheCellUnderItForItsDestination) {
  placed();
  ASSERT_EQ(link_.asks.size(), 1U);
  EXPECT_EQ(last_ask().vehicle, kId);
  EXPECT_EQ(last_ask().seq, 1U);
  EXPECT_EQ(last_ask().goals, std::vector<CellId>{kGoal});
  EXPECT_FALSE(last_ask().outside);
  EXPECT_FALSE(last_ask().priority.has_value());  // the rank only under the inheritance rule
  EXPECT_TRUE(world_.moves.empty());
}

TEST_F(Guided, AGrantToItsNewestAskStartsTheMoveAndTheArrivalAsksAgain) {
  GuidedVehicle& v = placed();
  link_.tell(move(1, Direction::East, 1));
  EXPECT_EQ(world_.moves, std::vector<Direction>{Direction::East});
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Moving);
  EXPECT_EQ(link_.asks.size(), 1U);  // nothing asked on the way
  v.arrived();
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_EQ(last_ask().seq, 2U);
  EXPECT_EQ(last_ask().chain, 1U);  // the request that holds the cells ahead
  EXPECT_EQ(v.steps(), 1U);
}

TEST_F(Guided, AGrantForAnAskItNoLongerWaitsOnIsDropped) {
  GuidedVehicle& v = placed();
  run_for(GuidedVehicleParams{}.ask_timeout_s);  // no answer: a new ask replaces it
  ASSERT_EQ(link_.asks.size(), 2U);
  link_.tell(move(1, Direction::East, 1));
  EXPECT_TRUE(world_.moves.empty());
  EXPECT_EQ(v.stats().stale_answers, 1U);
  link_.tell(move(2, Direction::East, 2));
  EXPECT_EQ(world_.moves.size(), 1U);
  link_.tell(move(2, Direction::East, 2));  // a duplicate, after it was used
  EXPECT_EQ(world_.moves.size(), 1U);
}

TEST_F(Guided, AGrantPastItsDeadlineIsNotUsed) {
  GuidedVehicleParams p;
  p.ask_timeout_s = 10.0;
  GuidedVehicle& v = placed(p);
  run_for(p.timing.use_window_s + 0.01);
  link_.tell(move(1, Direction::East, 1));
  EXPECT_TRUE(world_.moves.empty());
  EXPECT_EQ(v.stats().missed_deadlines, 1U);
  EXPECT_EQ(last_ask().seq, 2U);  // asks afresh at once
}

TEST_F(Guided, ARefusalMakesItWaitAndAskAgainAfterAPause) {
  GuidedVehicle& v = placed();
  Instruction wait = of(Instruction::Kind::Wait, 1);
  wait.blocked = Direction::East;
  link_.tell(wait);
  EXPECT_EQ(v.stats().waits, 1U);
  EXPECT_EQ(waits_for_.back(), Direction::East);
  run_for(0.49);  // the pause is uniform in [0.5, 1.5] x retry_wait_s
  EXPECT_EQ(link_.asks.size(), 1U);
  run_for(1.02);
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_EQ(last_ask().seq, 2U);
  EXPECT_EQ(v.stats().ask_timeouts, 0U);
  EXPECT_TRUE(world_.moves.empty());
}

TEST_F(Guided, AWayBeingClearedIsAskedForAgainSoon) {
  placed();
  Instruction wait = of(Instruction::Kind::Wait, 1);
  wait.soon = true;
  link_.tell(wait);
  run_for(0.41);  // [0.2, 0.4] x retry_wait_s
  EXPECT_EQ(link_.asks.size(), 2U);
}

TEST_F(Guided, ALostInstructionIsReplacedByANewAsk) {
  GuidedVehicle& v = placed();
  run_for(GuidedVehicleParams{}.ask_timeout_s - 0.01);
  EXPECT_EQ(link_.asks.size(), 1U);
  run_for(0.01);
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_EQ(last_ask().seq, 2U);
  EXPECT_EQ(v.stats().ask_timeouts, 1U);
}

TEST_F(Guided, ItDoesNotDriveIntoACellItSeesFailed) {
  GuidedVehicle& v = placed();
  seen_ = false;
  link_.tell(move(1, Direction::South, 1));
  EXPECT_TRUE(world_.moves.empty());
  EXPECT_EQ(v.stats().seen_failed, 1U);
  EXPECT_EQ(waits_for_.back(), Direction::South);
}

TEST_F(Guided, AtItsGoalItIsDone) {
  GuidedVehicle& v = placed();
  link_.tell(at_goal(1, kGoal));
  EXPECT_TRUE(v.done());
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Finished);
  EXPECT_EQ(v.goals_reached(), 1U);
  EXPECT_EQ(v.destinations_left(), 0U);
  run_for(5.0);
  EXPECT_EQ(link_.asks.size(), 1U);  // done: it asks nothing more
}

TEST_F(Guided, WithLeaveAtEndItLeavesAtItsLastGoal) {
  GuidedVehicleParams p;
  p.leave_at_end = true;
  GuidedVehicle& w = placed(p);
  link_.tell(at_goal(1, kGoal));
  EXPECT_EQ(w.phase(), GuidedVehicle::Phase::Left);
  EXPECT_TRUE(world_.left);
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_TRUE(last_ask().leaving);
}

TEST_F(Guided, ADetourIsAnnouncedOnArrivalAndFollowedByALongerPause) {
  GuidedVehicle& v = placed();
  link_.tell(move(1, Direction::North, 1, true));
  v.arrived();
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_TRUE(last_ask().notice_only);  // "I am here": the cell behind is released
  run_for(1.59);  // longer than any plain wait (1.5 x retry_wait_s)
  EXPECT_EQ(link_.asks.size(), 2U);
  run_for(1.02);
  EXPECT_EQ(link_.asks.size(), 3U);
  EXPECT_FALSE(last_ask().notice_only);
}

TEST_F(Guided, AParkedVehicleAskedToMakeWayStepsAsideAndComesBack) {
  GuidedVehicle& v = placed();
  link_.tell(at_goal(1, kGoal));
  Instruction push = of(Instruction::Kind::MakeWay, 0);
  push.blocked = Direction::West;
  link_.tell(push);
  EXPECT_EQ(v.stats().made_way, 1U);
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Resting);
  EXPECT_TRUE(last_ask().make_way);
  EXPECT_EQ(last_ask().make_way_avoid, Direction::West);
  EXPECT_EQ(last_ask().goals, std::vector<CellId>{kGoal});  // where it comes back to
}

TEST_F(Guided, ItWaitsOutsideUntilLetInThenDrivesToTheBayBookedForIt) {
  GuidedVehicleParams p;
  p.seek = BaySearch::Gradient;
  p.ranked = true;
  GuidedVehicle& v = make(p, {kGoal});
  v.arrive_outside(Position{2, 0});
  EXPECT_EQ(link_.entry_, (Position{2, 0}));
  ASSERT_EQ(link_.asks.size(), 1U);
  EXPECT_TRUE(last_ask().outside);
  EXPECT_EQ(last_ask().seek, BaySearch::Gradient);
  EXPECT_TRUE(last_ask().goals.empty());
  EXPECT_TRUE(last_ask().priority.has_value());
  Instruction enter = of(Instruction::Kind::Enter, 1);
  enter.chain = 1;
  enter.bay = kBay;
  link_.tell(enter);
  EXPECT_EQ(world_.at_, (Position{2, 0}));
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Resting);
  ASSERT_EQ(link_.asks.size(), 2U);
  EXPECT_EQ(last_ask().goals, std::vector<CellId>{kBay});  // the bay kept for it is its destination
  link_.tell(at_goal(2, kBay));
  EXPECT_EQ(v.bay(), kBay);
  EXPECT_TRUE(v.parked_at().has_value());
  EXPECT_EQ(v.goals_reached(), 0U);  // a bay is none of its destinations
  EXPECT_EQ(last_ask().goals, std::vector<CellId>{kGoal});  // on to them, no dwell
  EXPECT_EQ(last_ask().seek, BaySearch::None);
}

TEST_F(Guided, ASearchWithNoBayAndNoWayOnIsGivenUp) {
  GuidedVehicleParams p;
  p.seek = BaySearch::Greedy;
  GuidedVehicle& v = placed(p);
  EXPECT_EQ(last_ask().seek, BaySearch::Greedy);
  Instruction none = of(Instruction::Kind::Wait, 1);
  none.unreachable = true;
  link_.tell(none);
  EXPECT_EQ(v.stats().gave_up, 1U);
  EXPECT_EQ(last_ask().seek, BaySearch::None);
  EXPECT_EQ(last_ask().goals, std::vector<CellId>{kGoal});
}

// Drive-through: a grant that names the cells held beyond the first is one drive.
// The vehicle commits to it at once, and at each cell it passes it says only that
// it is there and carries on; at the last it asks again, under the same chain.
TEST_F(Guided, DrivesThroughTheCellsAGrantHoldsAndAsksAgainOnlyAtTheLast) {
  GuidedVehicle& v = granted_drive(true, {Direction::East, Direction::South});
  ASSERT_EQ(world_.through.size(), 1U);
  EXPECT_EQ(world_.through.front(), (std::vector<Direction>{Direction::East, Direction::South}));
  for (const Direction next : {Direction::East, Direction::South}) {
    v.arrived();
    EXPECT_EQ(world_.moves.back(), next);
    EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Moving);
    EXPECT_TRUE(last_ask().notice_only);
    EXPECT_EQ(last_ask().chain, 1U);
  }
  v.arrived();
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Resting);
  EXPECT_FALSE(last_ask().notice_only);
  EXPECT_EQ(last_ask().chain, 1U);
  EXPECT_EQ(last_ask().seq, 2U);
  EXPECT_EQ(world_.moves.size(), 3U);
  EXPECT_EQ(v.steps(), 3U);
}

// A world slower than its longest move: a cell of the drive reached after its
// deadline may have lapsed, so the vehicle goes no further and asks again.
TEST_F(Guided, DrivingThroughItStopsWhereTheNextCellsDeadlineHasGone) {
  GuidedVehicle& v = granted_drive(true, {Direction::East, Direction::East});
  run_for(to_seconds(GuidedVehicleParams{}.timing.use_deadline(2)) + 0.1);  // past the second cell's deadline
  v.arrived();
  EXPECT_EQ(world_.moves.size(), 1U);
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Resting);
  EXPECT_EQ(v.stats().missed_deadlines, 1U);
  EXPECT_FALSE(last_ask().notice_only);  // the notice, then a new ask
  EXPECT_TRUE(link_.asks[link_.asks.size() - 2].notice_only);
}

TEST_F(Guided, WithoutDriveThroughItStopsAtEveryCellAsTheGrantSays) {
  GuidedVehicle& v = granted_drive(false, {Direction::East});
  EXPECT_TRUE(world_.through.empty());
  v.arrived();
  EXPECT_EQ(v.phase(), GuidedVehicle::Phase::Resting);
  EXPECT_FALSE(last_ask().notice_only);
  EXPECT_EQ(world_.moves.size(), 1U);
}

// A detour is a step aside, never a drive: the vehicle stops there to let the other pass.
TEST_F(Guided, ADetourIsNeverDrivenThrough) {
  granted_drive(true, {Direction::East}, true);
  EXPECT_TRUE(world_.through.empty());
}

}  // namespace
}  // namespace afada
