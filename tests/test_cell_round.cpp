// A cell's routing round decides by itself whether to recompute: only when one of
// its latest copies of the neighbours' tables was replaced or dropped, the ports it
// may use changed, or its table was reset, since its last recompute.
#include <gtest/gtest.h>

#include <vector>

#include "cells/cell.hpp"

namespace afada {
namespace {

// The world outside one cell: records the recomputes asked for, and does them.
class FakeEnvironment : public CellEnvironment {
 public:
  SimTime now() const override { return now_; }
  void broadcast(CellId /*from*/, DirectionSet /*ports*/, CellMessage /*message*/) override {}
  void set_timer(CellId /*owner*/, SimTime /*at*/, TimerKind /*kind*/) override {}
  void recompute_table(CellId /*cell*/, RoutingTable& table, PortInputs inputs) override {
    asked.push_back(inputs);
    table.recompute(inputs);
  }
  void table_changed(CellId /*cell*/) override {}
  void send_to_vehicle(CellId /*from*/, VehicleId /*to*/, const Instruction& /*instruction*/) override {}
  bool floor_covered(CellId /*cell*/) const override { return false; }
  Rng& protocol_rng() override { return rng_; }
  ReservationCounters& reservation_counters() override { return counters_; }

  SimTime now_{0};
  std::vector<PortInputs> asked;

 private:
  Rng rng_{1, StreamPurpose::Test};
  ReservationCounters counters_;
};

SnapshotPtr table_of(TableWorkspace& ws, std::uint32_t keys, std::uint16_t dist_to_all) {
  SnapshotBuffer s = ws.new_snapshot();
  s->version = ws.take_version();
  s->words.assign(keys, static_cast<RouteWord>(dist_to_all << 3U));
  s->present = keys;
  return s;
}

class CellRound : public ::testing::Test {
 protected:
  static constexpr std::uint32_t kKeys = 4;
  CellRound() : cell_(config(), env_, ws_) {}
  static CellConfig config() {
    CellConfig c;
    c.id = CellId{0};
    c.key_count = kKeys;
    c.max_diameter = 10;
    c.may_route_via = {true, true, true, true};
    return c;
  }
  void receive(Direction port, const SnapshotPtr& table) { cell_.on_message(port, RoutingMessage{table, 10}); }
  // A neighbour plugged in at `port` that sends its table: the first round recomputes.
  void first_round_with(Direction port) {
    cell_.on_physical_connect(port);
    receive(port, table_of(ws_, kKeys, 1));
    ASSERT_EQ(rounds_recomputed(1), 1U);
  }
  std::size_t rounds_recomputed(int rounds) {
    for (int i = 0; i < rounds; ++i) cell_.on_timer(TimerKind::RoutingRound);
    return env_.asked.size();
  }

  TableWorkspace ws_;  // first: every snapshot's words live in it
  FakeEnvironment env_;
  Cell cell_;
};

TEST_F(CellRound, RecomputesOnlyWhenACopyWasReplaced) {
  cell_.on_physical_connect(Direction::East);
  const SnapshotPtr a = table_of(ws_, kKeys, 2);
  receive(Direction::East, a);
  EXPECT_EQ(rounds_recomputed(1), 1U);  // the first round: a new table
  ASSERT_EQ(env_.asked[0][index(Direction::East)], a);
  EXPECT_EQ(cell_.routing().dist(CellId{1}), 3);
  EXPECT_EQ(rounds_recomputed(3), 1U);  // nothing new: no recompute
  receive(Direction::East, a);          // the neighbour's table did not change
  EXPECT_EQ(rounds_recomputed(1), 1U);
  receive(Direction::East, table_of(ws_, kKeys, 4));  // it did
  EXPECT_EQ(rounds_recomputed(2), 2U);
  EXPECT_EQ(cell_.routing().dist(CellId{1}), 5);
}

TEST_F(CellRound, RecomputesWhenAPortGoesOrItsTableIsReset) {
  first_round_with(Direction::North);
  cell_.on_physical_disconnect(Direction::North);  // the copy goes with the link
  EXPECT_EQ(rounds_recomputed(2), 2U);
  EXPECT_EQ(env_.asked[1][index(Direction::North)], nullptr);
  EXPECT_EQ(cell_.routing().dist(CellId{1}), kNoRoute);
  Rng rng(3, StreamPurpose::Test);
  cell_.recover(RecoveryState::Empty, rng);  // a reboot with an empty table
  EXPECT_EQ(rounds_recomputed(2), 3U);
  EXPECT_EQ(cell_.routing().dist(CellId{0}), 0);
}

// After a reboot into garbage the ports are down until heard; a port that comes
// up brings its (garbage) copy into the inputs, with nothing received meanwhile.
TEST_F(CellRound, RecomputesWhenAPortComesUpWithACopyItHeld) {
  first_round_with(Direction::South);
  Rng rng(5, StreamPurpose::Test);
  cell_.recover(RecoveryState::Corrupt, rng);
  EXPECT_EQ(rounds_recomputed(2), 2U);  // the reset table, no port up yet
  EXPECT_EQ(env_.asked[1][index(Direction::South)], nullptr);
  cell_.on_message(Direction::South, HeartbeatMessage{});  // heard: the port is up again
  EXPECT_EQ(rounds_recomputed(2), 3U);
  EXPECT_NE(env_.asked[2][index(Direction::South)], nullptr);  // the garbage copy, as Algorithm 1 has it
}

}  // namespace
}  // namespace afada
