// The reservation protocol (cells/cell_reservation.hpp) message by message: a few
// cells on a fake floor that holds every message in flight until the test
// delivers, loses or repeats it, and records what the cells tell the vehicles.
#include <gtest/gtest.h>

#include <deque>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cells/cell.hpp"

namespace afada {
namespace {

struct Sent {
  CellId from;
  CellId to;
  Direction port;  // where it arrives at `to`
  CellMessage message;
};
struct Told {
  CellId from;
  VehicleId to;
  Instruction instruction;
};

// Cells on a map of rows: '.' a cell, 'B' a parking bay, '#' none; id = y * width + x.
class FakeFloor : public CellEnvironment {
 public:
  FakeFloor(const std::vector<std::string>& rows, const ReservationParams& rp)
      : rows_(rows), width_(static_cast<int>(rows[0].size())), covered_(rows.size() * rows[0].size(), false) {
    const auto keys = static_cast<std::uint32_t>(covered_.size());
    for (std::uint32_t id = 0; id < keys; ++id) {
      cells_.push_back(present(static_cast<int>(id)) ? std::make_unique<Cell>(config(static_cast<int>(id), keys, rp), *this, ws_)
                                                     : nullptr);
    }
    for (auto& c : cells_) {
      if (!c) continue;
      for (Direction d : kDirections) {
        if (neighbour(static_cast<int>(c->id().value), d)) c->on_physical_connect(d);
      }
    }
    for (auto& c : cells_) {
      if (c) c->start();
    }
    deliver_all();
    // A round broadcasts the table of the round before: a hop takes two.
    for (std::size_t round = 0; round < 2 * cells_.size() + 2; ++round) routing_round();
    told.clear();
  }

  FakeFloor(const FakeFloor&) = delete;
  FakeFloor& operator=(const FakeFloor&) = delete;
  ~FakeFloor() override { in_flight.clear(); }  // tables in flight go before the workspace

  Cell& cell(int id) { return *cells_[static_cast<std::size_t>(id)]; }
  // Every cell broadcasts its table and bay distance once, and all is delivered.
  void routing_round() {
    for (auto& c : cells_) {
      if (c) c->on_timer(TimerKind::RoutingRound);
    }
    deliver_all();
  }
  // The floor sensor: a vehicle body came onto the cell or left it.
  void cover(int id, bool on = true) {
    covered_[static_cast<std::size_t>(id)] = on;
    cell(id).on_floor_changed();
  }
  // A vehicle's move from one cell to the next, as the floor senses it.
  void move(int from, int to) {
    cover(to);
    cover(from, false);
  }
  Sent deliver() {
    Sent s = take();
    cell(static_cast<int>(s.to.value)).on_message(s.port, s.message);
    return s;
  }
  Sent lose() { return take(); }
  void deliver_all() {
    while (!in_flight.empty()) deliver();
  }
  // Time passes, and the cell's reservation timer fires.
  void fire_reservation_timer(int id, double after_s) {
    now_ = now_ + from_seconds(after_s);
    cell(id).on_timer(TimerKind::Reservation);
  }
  const Instruction& last_told(VehicleId v) const {
    for (auto it = told.rbegin(); it != told.rend(); ++it) {
      if (it->to == v) return it->instruction;
    }
    throw std::logic_error("nothing told to the vehicle");
  }
  std::size_t told_to(VehicleId v) const {
    std::size_t n = 0;
    for (const Told& t : told) n += t.to == v ? 1 : 0;
    return n;
  }

  // CellEnvironment
  SimTime now() const override { return now_; }
  void broadcast(CellId from, DirectionSet ports, CellMessage message) override {
    for (Direction d : kDirections) {
      if (!ports.contains(d)) continue;
      if (const std::optional<int> to = neighbour(static_cast<int>(from.value), d)) {
        in_flight.push_back(Sent{from, CellId{static_cast<std::uint32_t>(*to)}, opposite(d), message});
      }
    }
  }
  void set_timer(CellId /*owner*/, SimTime /*at*/, TimerKind /*kind*/) override {}
  void recompute_table(CellId /*cell*/, RoutingTable& table, PortInputs inputs) override { table.recompute(inputs); }
  void table_changed(CellId /*cell*/) override {}
  void send_to_vehicle(CellId from, VehicleId to, const Instruction& instruction) override {
    told.push_back(Told{from, to, instruction});
  }
  bool floor_covered(CellId cell) const override { return covered_[cell.value]; }
  Rng& protocol_rng() override { return rng_; }
  ReservationCounters& reservation_counters() override { return counters; }

  std::deque<Sent> in_flight;
  std::vector<Told> told;
  ReservationCounters counters;

 private:
  Sent take() {
    if (in_flight.empty()) throw std::logic_error("no message in flight");
    Sent s = in_flight.front();
    in_flight.pop_front();
    return s;
  }
  char at(int x, int y) const {
    if (y < 0 || y >= static_cast<int>(rows_.size()) || x < 0 || x >= width_) return '#';
    return rows_[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
  }
  bool present(int id) const { return at(id % width_, id / width_) != '#'; }
  std::optional<int> neighbour(int id, Direction d) const {
    const Position q = step(Position{id % width_, id / width_}, d);
    if (at(q.x, q.y) == '#') return std::nullopt;
    return q.y * width_ + q.x;
  }
  CellConfig config(int id, std::uint32_t keys, const ReservationParams& rp) const {
    CellConfig c;
    c.id = CellId{static_cast<std::uint32_t>(id)};
    c.key_count = keys;
    c.max_diameter = 20;
    c.is_bay = at(id % width_, id / width_) == 'B';
    for (Direction d : kDirections) {
      const std::optional<int> n = neighbour(id, d);
      c.may_route_via[index(d)] = n.has_value();
      if (!n) continue;
      c.neighbour_at[index(d)] = CellId{static_cast<std::uint32_t>(*n)};
      c.bay_at[index(d)] = at(*n % width_, *n / width_) == 'B';
    }
    c.reservation = rp;
    return c;
  }

  TableWorkspace ws_;  // first: every table's words live in it
  std::vector<std::string> rows_;
  int width_;
  std::vector<bool> covered_;
  SimTime now_{0};
  Rng rng_{1, StreamPurpose::Test};
  std::vector<std::unique_ptr<Cell>> cells_;
};

ReservationParams rule(ReservationParams::TieBreak t, double random_choice = 0.0) {
  ReservationParams p;
  p.tie_break = t;
  p.random_choice = random_choice;
  return p;
}
ReservationParams paper() { return rule(ReservationParams::TieBreak::Random); }

VehicleAsk ask(std::uint32_t vehicle, std::uint32_t seq, std::vector<std::uint32_t> goals) {
  VehicleAsk a;
  a.vehicle = VehicleId{vehicle};
  a.seq = seq;
  for (std::uint32_t g : goals) a.goals.push_back(CellId{g});
  return a;
}
VehicleAsk ranked(VehicleAsk a, std::uint8_t level, std::int64_t since_us) {
  a.priority = Priority{level, since_us, a.vehicle.value};
  return a;
}

template <class M>
const M& as(const Sent& s) {
  const M* m = std::get_if<M>(&s.message);
  if (m == nullptr) throw std::logic_error("another kind of message");
  return *m;
}
template <class M>
bool is(const Sent& s) {
  return std::holds_alternative<M>(s.message);
}

constexpr VehicleId kV7{7};
constexpr VehicleId kV8{8};

// Vehicle 7 on cell 0 of a row of four, its ask sent and the request delivered.
class Row : public ::testing::Test {
 protected:
  explicit Row(const ReservationParams& rp = paper()) : f_({"...."}, rp) {}
  void ask_from_0(std::uint32_t seq = 1, std::uint32_t chain = 0) {
    f_.cover(0);
    VehicleAsk a = ask(7, seq, {3});
    a.chain = chain;
    f_.cell(0).on_vehicle(a);
  }
  FakeFloor f_;
};

TEST_F(Row, AFreeNeighbourGrants) {
  ask_from_0();
  ASSERT_EQ(f_.in_flight.size(), 1U);
  const Sent q = f_.deliver();
  EXPECT_EQ(q.to, CellId{1});
  EXPECT_EQ(q.port, Direction::West);
  EXPECT_EQ(as<ReserveRequest>(q).vehicle, kV7);
  EXPECT_EQ(as<ReserveRequest>(q).goal, CellId{3});
  EXPECT_EQ(f_.cell(1).reserved_for(), kV7);
  ASSERT_EQ(f_.in_flight.size(), 1U);
  const Sent a = f_.deliver();
  EXPECT_EQ(a.to, CellId{0});
  EXPECT_EQ(as<ReserveReply>(a).granted, 1);
  const Instruction& i = f_.last_told(kV7);
  EXPECT_EQ(i.kind, Instruction::Kind::Move);
  EXPECT_EQ(i.port, Direction::East);
  EXPECT_EQ(i.seq, 1U);
  EXPECT_EQ(i.chain, 1U);
  EXPECT_EQ(f_.counters.requests, 1U);
  EXPECT_EQ(f_.counters.grants, 1U);
}

TEST_F(Row, AnOccupiedNeighbourRefuses) {
  f_.cover(1);
  VehicleAsk here = ask(8, 1, {});
  here.notice_only = true;
  f_.cell(1).on_vehicle(here);  // vehicle 8 stands on cell 1
  ask_from_0();
  f_.deliver();
  const Sent a = f_.deliver();
  EXPECT_EQ(as<ReserveReply>(a).granted, 0);
  EXPECT_EQ(as<ReserveReply>(a).blocker, kV8);
  EXPECT_FALSE(as<ReserveReply>(a).blocker_parked);
  const Instruction& i = f_.last_told(kV7);
  EXPECT_EQ(i.kind, Instruction::Kind::Wait);
  EXPECT_EQ(i.blocked, Direction::East);
  EXPECT_EQ(f_.cell(1).reserved_for(), kV8);
  EXPECT_EQ(f_.counters.refusals, 1U);
}

TEST_F(Row, ACellPromisedToAnotherRefuses) {
  f_.cover(3);
  f_.cell(3).on_vehicle(ask(8, 1, {0}));  // vehicle 8 on cell 3 asks cell 2
  f_.deliver();
  f_.deliver();
  ASSERT_EQ(f_.cell(2).reserved_for(), kV8);  // promised, nobody on it yet
  f_.cover(1);
  f_.cell(1).on_vehicle(ask(7, 1, {3}));
  const Sent q = f_.deliver();
  EXPECT_EQ(q.to, CellId{2});
  const Sent a = f_.deliver();
  EXPECT_EQ(as<ReserveReply>(a).granted, 0);
  EXPECT_EQ(as<ReserveReply>(a).blocker, kV8);
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Wait);
  EXPECT_EQ(f_.cell(2).reserved_for(), kV8);
}

TEST_F(Row, TheCellLeftIsReleasedWhenTheVehicleArrives) {
  ask_from_0();
  f_.deliver_all();
  f_.move(0, 1);
  EXPECT_EQ(f_.cell(0).reserved_for(), kV7);  // floor clear, but no release yet
  f_.cell(1).on_vehicle(ask(7, 2, {3}));      // step 7: the vehicle asks its new cell
  ASSERT_FALSE(f_.in_flight.empty());
  const Sent r = f_.deliver();
  EXPECT_EQ(r.to, CellId{0});
  EXPECT_EQ(as<ReleaseMessage>(r).vehicle, kV7);
  EXPECT_EQ(f_.cell(0).reserved_for(), std::nullopt);
  EXPECT_EQ(f_.counters.release_fallbacks, 0U);
}

TEST_F(Row, ALostReleaseFreesTheCellAfterTheFallback) {
  ask_from_0();
  f_.deliver_all();
  f_.move(0, 1);
  f_.cell(1).on_vehicle(ask(7, 2, {3}));
  ASSERT_TRUE(is<ReleaseMessage>(f_.lose()));
  f_.fire_reservation_timer(0, 0.5);
  EXPECT_EQ(f_.cell(0).reserved_for(), kV7);
  f_.fire_reservation_timer(0, 0.5);  // release_fallback_s after the floor cleared
  EXPECT_EQ(f_.cell(0).reserved_for(), std::nullopt);
  EXPECT_EQ(f_.counters.release_fallbacks, 1U);
}

TEST_F(Row, AnUnusedGrantLapsesAfterItsLease) {
  ask_from_0();
  f_.deliver_all();
  const double lease_s = to_seconds(ReservationTiming{}.lease(1));
  f_.fire_reservation_timer(1, lease_s - 0.01);
  EXPECT_EQ(f_.cell(1).reserved_for(), kV7);
  f_.fire_reservation_timer(1, 0.01);
  EXPECT_EQ(f_.cell(1).reserved_for(), std::nullopt);
  EXPECT_EQ(f_.counters.lease_expiries, 1U);
}

TEST_F(Row, ADuplicateRequestDoesNotGrantTwice) {
  ask_from_0();
  const Sent q = f_.in_flight.front();
  f_.in_flight.push_back(q);  // the channel duplicated it
  f_.deliver();
  f_.deliver();
  ASSERT_EQ(f_.in_flight.size(), 2U);  // the same answer, twice
  EXPECT_EQ(as<ReserveReply>(f_.in_flight[0]).granted, 1);
  EXPECT_EQ(as<ReserveReply>(f_.in_flight[1]).granted, 1);
  EXPECT_EQ(f_.counters.grants, 1U);
  EXPECT_EQ(f_.counters.superseded, 0U);
  f_.deliver_all();
  EXPECT_EQ(f_.told_to(kV7), 1U);  // the second answer is dropped
}

TEST_F(Row, ADuplicateAskGetsTheSameAnswerAndNoNewRequest) {
  ask_from_0();
  f_.deliver_all();
  f_.cell(0).on_vehicle(ask(7, 1, {3}));  // the vehicle link duplicated the ask
  EXPECT_TRUE(f_.in_flight.empty());
  EXPECT_EQ(f_.told_to(kV7), 2U);
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Move);
  EXPECT_EQ(f_.counters.requests, 1U);
}

TEST_F(Row, ALostReplyIsARefusalAndALateOneIsDropped) {
  ask_from_0();
  f_.deliver();
  const Sent late = f_.lose();
  f_.fire_reservation_timer(0, ReservationParams{}.reply_timeout_s);
  EXPECT_EQ(f_.counters.reply_timeouts, 1U);
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Wait);
  f_.in_flight.push_back(late);
  f_.deliver();
  EXPECT_EQ(f_.told_to(kV7), 1U);
}

// Multi-step: a cell that grants forwards along next[g]; the grants come back in
// reverse order, and the vehicle, arriving, is sent on at once.
class MultiStep : public Row {
 protected:
  static ReservationParams params() {
    ReservationParams p = paper();
    p.horizon = 3;
    return p;
  }
  MultiStep() : Row(params()) {}
};

TEST_F(MultiStep, ForwardsAheadAndSendsTheVehicleOn) {
  ask_from_0();
  const Sent first = f_.deliver();
  const Sent second = f_.deliver();
  EXPECT_EQ(second.from, CellId{1});
  EXPECT_EQ(second.to, CellId{2});
  EXPECT_EQ(as<ReserveRequest>(second).depth, 2);
  EXPECT_LT(as<ReserveRequest>(second).budget, as<ReserveRequest>(first).budget);
  const Sent third = f_.deliver();
  EXPECT_EQ(third.to, CellId{3});
  EXPECT_EQ(as<ReserveRequest>(third).depth, 3);
  for (const auto& [to, granted] : {std::pair{2U, 1}, {1U, 2}, {0U, 3}}) {
    const Sent a = f_.deliver();
    EXPECT_EQ(a.to, CellId{to});
    EXPECT_EQ(as<ReserveReply>(a).granted, granted);
  }
  for (int c = 1; c <= 3; ++c) EXPECT_EQ(f_.cell(c).reserved_for(), kV7);
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Move);
  f_.move(0, 1);
  VehicleAsk at1 = ask(7, 2, {3});
  at1.chain = 1;
  f_.cell(1).on_vehicle(at1);
  const Instruction& i = f_.last_told(kV7);
  EXPECT_EQ(i.kind, Instruction::Kind::Move);
  EXPECT_EQ(i.depth, 2);
  EXPECT_EQ(i.chain, 1U);
  ASSERT_EQ(f_.in_flight.size(), 1U);  // the release only: no new request
  EXPECT_TRUE(is<ReleaseMessage>(f_.in_flight.front()));
  EXPECT_EQ(f_.counters.requests, 1U);
}

// Drive-through: the replies name the ports they hold beyond their cell, so the
// vehicle is told its whole way at once; passing a cell it only says it is there,
// and each cell it passed is released by the next, asking nothing new.
class DriveThrough : public Row {
 protected:
  static ReservationParams params() {
    ReservationParams p = paper();
    p.horizon = 3;
    p.drive_through = true;
    return p;
  }
  DriveThrough() : Row(params()) {}
};

TEST_F(DriveThrough, TheGrantNamesTheCellsHeldBeyondTheFirst) {
  ask_from_0();
  for (int k = 0; k < 3; ++k) f_.deliver();  // the request and its two forwards
  for (const auto& [to, onward] : {std::pair{2U, std::size_t{0}}, {1U, std::size_t{1}}, {0U, std::size_t{2}}}) {
    const Sent a = f_.deliver();
    EXPECT_EQ(a.to, CellId{to});
    EXPECT_EQ(as<ReserveReply>(a).onward, std::vector<Direction>(onward, Direction::East));
  }
  const Instruction& i = f_.last_told(kV7);
  EXPECT_EQ(i.kind, Instruction::Kind::Move);
  EXPECT_EQ(i.port, Direction::East);
  EXPECT_EQ(i.onward, (std::vector<Direction>{Direction::East, Direction::East}));
  // Passing cell 1 and then cell 2, with "I am here" only: each releases the cell
  // behind, and nobody asks anything new.
  for (std::uint32_t c = 1; c <= 2; ++c) {
    f_.move(c - 1, c);
    VehicleAsk notice = ask(7, 1, {3});
    notice.chain = 1;
    notice.notice_only = true;
    f_.cell(c).on_vehicle(notice);
    f_.deliver_all();
    EXPECT_FALSE(f_.cell(c - 1).reserved_for().has_value()) << "cell " << c - 1 << " is free once passed";
  }
  EXPECT_EQ(f_.counters.requests, 1U);
  EXPECT_EQ(f_.cell(3).reserved_for(), kV7);  // still held for it, the end of its drive
}

TEST_F(MultiStep, WithoutDriveThroughTheGrantNamesNoCellsBeyond) {
  ask_from_0();
  f_.deliver_all();
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Move);
  EXPECT_TRUE(f_.last_told(kV7).onward.empty());
}

// Two rows of three: from cell 0 to cell 2 the way is east (cell 1), the other
// way south (cell 3). Vehicle `moving` on cell 0 asks for 2; vehicle `blocking`
// stands on cell 1 and waits itself.
class Meeting {
 public:
  Meeting(const ReservationParams& rp, std::uint32_t moving, std::uint32_t blocking) : f({"...", "..."}, rp), v(moving) {
    f.cover(1);
    f.cover(0);
    f.cell(1).on_vehicle(ask(blocking, 1, {0}));  // refused: cell 0 is covered
    f.deliver_all();
    f.cell(0).on_vehicle(ask(moving, 1, {2}));
    f.deliver_all();
  }
  // Where the vehicle's next request goes.
  CellId asks_again() {
    f.cell(0).on_vehicle(ask(v, 2, {2}));
    return f.in_flight.front().to;
  }
  FakeFloor f;
  std::uint32_t v;
};

TEST(TieBreak, UnderPriorityOnlyTheHigherIdTakesTheRandomChoice) {
  Meeting lower(rule(ReservationParams::TieBreak::Priority, 1.0), 9, 3);
  EXPECT_EQ(lower.f.last_told(VehicleId{9}).kind, Instruction::Kind::Wait);
  EXPECT_EQ(lower.asks_again(), CellId{3});  // 9 yields to 3: the other way
  Meeting higher(rule(ReservationParams::TieBreak::Priority, 1.0), 3, 9);
  EXPECT_EQ(higher.asks_again(), CellId{1});  // 3 stands firm: next[g] again
}

TEST(TieBreak, UnderPriorityARefusedHigherVehiclePushesAWaitingLowerOne) {
  Meeting m(rule(ReservationParams::TieBreak::Priority, 1.0), 3, 9);
  const Instruction& i = m.f.last_told(VehicleId{9});
  EXPECT_EQ(i.kind, Instruction::Kind::MakeWay);
  EXPECT_EQ(i.blocked, Direction::West);
  ReservationParams no_push = rule(ReservationParams::TieBreak::Priority, 1.0);
  no_push.push = false;
  Meeting n(no_push, 3, 9);
  EXPECT_EQ(n.f.last_told(VehicleId{9}).kind, Instruction::Kind::Wait);
}

TEST(TieBreak, TheRandomRuleLetsBothTakeTheRandomChoice) {
  Meeting higher(rule(ReservationParams::TieBreak::Random, 1.0), 3, 9);
  EXPECT_EQ(higher.asks_again(), CellId{3});
  EXPECT_EQ(higher.f.last_told(VehicleId{9}).kind, Instruction::Kind::Wait);  // no push under random
  Meeting never(rule(ReservationParams::TieBreak::Random, 0.0), 3, 9);
  EXPECT_EQ(never.asks_again(), CellId{1});
}

// The inheritance rule on a row: vehicle 5 (a task of t = 0) on cell `from` asks
// for cell `from + 1`, where vehicle 6 rests at its last destination.
class Inheritance : public ::testing::Test {
 protected:
  explicit Inheritance(const std::vector<std::string>& rows = {"...."})
      : f_(rows, rule(ReservationParams::TieBreak::Inherit)) {}
  void meet(int from, std::uint32_t goal) {
    from_ = from;
    goal_ = goal;
    const int at = from + 1;
    f_.cover(at);
    f_.cell(at).on_vehicle(ranked(ask(6, 1, {static_cast<std::uint32_t>(at)}), 1, 0));
    ASSERT_EQ(f_.last_told(VehicleId{6}).kind, Instruction::Kind::AtGoal);
    f_.cover(from);
    high_ask();
  }
  void high_ask() { f_.cell(from_).on_vehicle(ranked(ask(5, ++seq_, {goal_}), 1, 0)); }
  VehicleAsk make_way(std::uint32_t seq) {
    VehicleAsk a = ranked(ask(6, seq, {static_cast<std::uint32_t>(from_ + 1)}), 0, 0);
    a.make_way = true;
    a.make_way_avoid = Direction::West;
    return a;
  }
  FakeFloor f_;
  int from_ = 0;
  std::uint32_t goal_ = 0;
  std::uint32_t seq_ = 0;
};

TEST_F(Inheritance, AHigherWaiterMakesALowerVehicleYield) {
  meet(0, 3);
  const Sent q = f_.deliver();
  ASSERT_TRUE(as<ReserveRequest>(q).priority.has_value());
  const Sent a = f_.deliver();
  EXPECT_EQ(as<ReserveReply>(a).refusal, ReserveReply::Refusal::Clearing);
  EXPECT_EQ(f_.counters.inheritances, 1U);
  const Instruction& push = f_.last_told(VehicleId{6});
  EXPECT_EQ(push.kind, Instruction::Kind::MakeWay);
  EXPECT_EQ(push.blocked, Direction::West);
  EXPECT_TRUE(f_.last_told(VehicleId{5}).soon);  // ask again soon: the way is being cleared
  // Vehicle 6 moves off with vehicle 5's rank, away from it, and the search so far.
  f_.cell(1).on_vehicle(make_way(2));
  ASSERT_EQ(f_.in_flight.size(), 1U);
  const Sent on = f_.in_flight.front();
  EXPECT_EQ(on.to, CellId{2});
  const ReserveRequest& r = as<ReserveRequest>(on);
  ASSERT_TRUE(r.priority.has_value());
  EXPECT_EQ(r.priority->vehicle, 5U);
  EXPECT_EQ(r.searched, (std::vector<CellId>{CellId{0}, CellId{1}}));
}

TEST_F(Inheritance, ALowerVehicleDoesNotPushAHigherOne) {
  meet(0, 3);
  f_.deliver_all();
  // Vehicle 8, resting (level 0) on cell 2, asks for cell 1: it ranks below the
  // vehicle it would push, and below vehicle 5, for which cell 1 is kept.
  f_.cover(2);
  f_.cell(2).on_vehicle(ranked(ask(8, 1, {0}), 0, 5));
  f_.deliver();
  const Sent a = f_.deliver();
  EXPECT_EQ(as<ReserveReply>(a).granted, 0);
  EXPECT_EQ(as<ReserveReply>(a).refusal, ReserveReply::Refusal::Busy);
  EXPECT_EQ(f_.counters.inheritances, 1U);
}

// A dead end: cell 2 has no neighbour but cell 1, whose other ways are west (0)
// and south (4).
class Backtrack : public Inheritance {
 protected:
  Backtrack() : Inheritance({"...", ".##"}) {}
};

TEST_F(Backtrack, APushWithNoWayOutIsReportedStuckAndTheAskerTriesAnother) {
  meet(1, 2);
  f_.deliver_all();
  f_.cell(2).on_vehicle(make_way(2));  // no way but back towards the asker
  EXPECT_TRUE(f_.in_flight.empty());
  EXPECT_EQ(f_.last_told(VehicleId{6}).kind, Instruction::Kind::Wait);
  high_ask();  // the same way again: now it hears why
  f_.deliver();
  const Sent a = f_.deliver();
  EXPECT_EQ(as<ReserveReply>(a).refusal, ReserveReply::Refusal::Stuck);
  EXPECT_EQ(f_.counters.backtracks, 1U);
  high_ask();
  ASSERT_EQ(f_.in_flight.size(), 1U);
  EXPECT_EQ(f_.in_flight.front().to, CellId{0});  // another way, away from the dead end
}

// Bay booking on "..B": entry 0, aisle 1, bay 2.
class Booking : public ::testing::Test {
 protected:
  Booking() : f_({"..B"}, rule(ReservationParams::TieBreak::Inherit)) {}
  VehicleAsk outside(std::uint32_t v, std::uint32_t seq) {
    VehicleAsk a = ranked(ask(v, seq, {}), 1, 0);
    a.outside = true;
    a.seek = BaySearch::Gradient;
    return a;
  }
  // Vehicle 7, let in with the bay booked for it, drives there (cell by cell).
  void park_7() {
    f_.cell(0).on_vehicle(outside(7, 1));
    f_.deliver_all();
    f_.cell(0).on_vehicle(outside(7, 2));
    ASSERT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Enter);
    f_.cover(0);
    std::uint32_t seq = 3;
    for (int c = 0; c < 2; ++c) {
      f_.cell(c).on_vehicle(ranked(ask(7, seq++, {2}), 1, 0));
      f_.deliver_all();
      ASSERT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Move);
      f_.move(c, c + 1);
    }
    f_.cell(2).on_vehicle(ranked(ask(7, seq, {2}), 1, 0));
    f_.deliver_all();
    ASSERT_EQ(f_.last_told(kV7).kind, Instruction::Kind::AtGoal);
  }
  FakeFloor f_;
};

TEST_F(Booking, AnEntryLetsAVehicleInOnceABayIsBookedForIt) {
  EXPECT_EQ(f_.cell(0).bay_distance(), 2);
  f_.cell(0).on_vehicle(outside(7, 1));
  EXPECT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Wait);
  EXPECT_TRUE(f_.last_told(kV7).soon);
  ASSERT_EQ(f_.in_flight.size(), 1U);
  EXPECT_TRUE(is<BookRequest>(f_.deliver()));
  EXPECT_TRUE(is<BookRequest>(f_.deliver()));  // passed on down the gradient to the bay
  const Sent back = f_.deliver();
  EXPECT_EQ(as<BookReply>(back).bay, CellId{2});
  f_.deliver();
  EXPECT_EQ(f_.cell(2).bay_distance(), 20);  // no longer vacant
  f_.cell(0).on_vehicle(outside(7, 2));
  const Instruction& i = f_.last_told(kV7);
  EXPECT_EQ(i.kind, Instruction::Kind::Enter);
  EXPECT_EQ(i.bay, CellId{2});
}

TEST_F(Booking, ABayIsBookedOnce) {
  f_.cell(0).on_vehicle(outside(7, 1));
  f_.deliver_all();
  f_.cell(0).on_vehicle(outside(7, 2));  // in, the entry's booking done
  f_.cell(0).on_vehicle(outside(8, 1));  // the next one books: the same bay answers no
  ASSERT_EQ(f_.in_flight.size(), 1U);
  f_.deliver();
  f_.deliver();
  const Sent back = f_.deliver();
  EXPECT_EQ(as<BookReply>(back).bay, std::nullopt);
  f_.deliver();
  f_.cell(0).on_vehicle(outside(8, 2));
  EXPECT_EQ(f_.last_told(kV8).kind, Instruction::Kind::Wait);
}

TEST_F(Booking, ABayIsFreedWhenItsCarHasLeftTheSystem) {
  park_7();
  f_.routing_round();
  EXPECT_EQ(f_.cell(2).bay_distance(), 20);  // taken
  f_.cell(2).on_vehicle(ranked(ask(7, 10, {0}), 1, 0));  // on its way out, after its stay
  f_.deliver_all();
  ASSERT_EQ(f_.last_told(kV7).kind, Instruction::Kind::Move);
  f_.move(2, 1);
  f_.cell(1).on_vehicle(ranked(ask(7, 11, {0}), 1, 0));
  f_.deliver_all();  // the release frees the bay's hold
  EXPECT_EQ(f_.cell(2).reserved_for(), std::nullopt);
  f_.routing_round();
  EXPECT_EQ(f_.cell(2).bay_distance(), 20);  // its car is still inside
  VehicleAsk gone = ask(7, 12, {});
  gone.leaving = true;
  gone.bay = CellId{2};
  f_.cell(1).on_vehicle(gone);  // it leaves the system here: word goes to the bay
  ASSERT_FALSE(f_.in_flight.empty());
  EXPECT_TRUE(is<BayFreed>(f_.in_flight.front()));
  f_.deliver_all();
  f_.cover(1, false);
  f_.routing_round();
  EXPECT_EQ(f_.cell(2).bay_distance(), 0);
}

}  // namespace
}  // namespace afada
