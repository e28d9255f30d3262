// ConnectionDetector: physical connect/disconnect plus heartbeat liveness, with one
// timeout check per cell at the earliest deadline of its ports.
#include <gtest/gtest.h>

#include "cells/connection_detector.hpp"

namespace afada {
namespace {

SimTime us(std::int64_t v) { return SimTime{v}; }
constexpr SimDuration kTimeout{1000};

// Runs the cell's check chain the way Cell does, until `until`; returns when each
// port went down.
std::array<std::optional<SimTime>, 4> run_checks(ConnectionDetector& d, std::optional<SimTime> first, SimTime until) {
  std::array<std::optional<SimTime>, 4> down{};
  std::optional<SimTime> at = first;
  while (at && *at <= until) {
    const auto c = d.check(*at);
    for (Direction p : kDirections) {
      if (c.went_down.contains(p)) down[index(p)] = *at;
    }
    at = c.check_at;
  }
  return down;
}

TEST(ConnectionDetector, StartsWithNothingConnected) {
  ConnectionDetector d(kTimeout);
  for (Direction p : kDirections) {
    EXPECT_FALSE(d.is_up(p));
    EXPECT_FALSE(d.is_physical(p));
  }
}

TEST(ConnectionDetector, APluggedInLinkIsUpOnlyOnceHeard) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  EXPECT_TRUE(d.is_physical(Direction::East));
  EXPECT_FALSE(d.is_up(Direction::East));
  const auto h = d.heard(Direction::East, us(100));
  EXPECT_TRUE(h.came_up);
  EXPECT_EQ(h.check_at, us(1100));
  EXPECT_TRUE(d.is_up(Direction::East));
}

TEST(ConnectionDetector, OneCheckChainPerCell) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  d.physical_connect(Direction::West);
  EXPECT_TRUE(d.heard(Direction::East, us(100)).check_at.has_value());
  const auto again = d.heard(Direction::West, us(200));
  EXPECT_TRUE(again.came_up);
  EXPECT_FALSE(again.check_at.has_value());  // the pending check covers it
  EXPECT_FALSE(d.heard(Direction::East, us(300)).check_at.has_value());
}

TEST(ConnectionDetector, EachPortGoesDownAtExactlyItsOwnDeadline) {
  ConnectionDetector d(kTimeout);
  for (Direction p : kDirections) d.physical_connect(p);
  const auto first = d.heard(Direction::North, us(0)).check_at;
  d.heard(Direction::East, us(250));
  d.heard(Direction::South, us(600));
  d.heard(Direction::North, us(700));  // heard again: its deadline moves to 1700
  // West is never heard and never up.
  const auto down = run_checks(d, first, us(10'000));
  EXPECT_EQ(down[index(Direction::North)], us(1700));
  EXPECT_EQ(down[index(Direction::East)], us(1250));
  EXPECT_EQ(down[index(Direction::South)], us(1600));
  EXPECT_FALSE(down[index(Direction::West)].has_value());
  for (Direction p : kDirections) EXPECT_FALSE(d.is_up(p));
}

TEST(ConnectionDetector, HeartbeatsKeepAPortUpAndTheChainEndsWhenAllAreDown) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::South);
  std::optional<SimTime> chain = d.heard(Direction::South, us(0)).check_at;
  for (std::int64_t t = 300; t <= 3000; t += 300) {
    // Checks that fall due before this heartbeat run first, as in the event queue.
    while (chain && *chain < us(t)) {
      const auto c = d.check(*chain);
      EXPECT_TRUE(c.went_down.empty());
      chain = c.check_at;
    }
    const auto h = d.heard(Direction::South, us(t));
    if (h.check_at) chain = h.check_at;
  }
  EXPECT_TRUE(d.is_up(Direction::South));
  const auto down = run_checks(d, chain, us(100'000));
  EXPECT_EQ(down[index(Direction::South)], us(4000));                     // last heard at 3000
  EXPECT_TRUE(d.heard(Direction::South, us(5000)).check_at.has_value());  // a new chain
}

TEST(ConnectionDetector, PhysicalDisconnectTakesItDownAtOnce) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  d.heard(Direction::North, us(10));
  EXPECT_TRUE(d.physical_disconnect(Direction::North));
  EXPECT_FALSE(d.is_up(Direction::North));
  EXPECT_FALSE(d.is_physical(Direction::North));
  EXPECT_FALSE(d.physical_disconnect(Direction::North));  // was not up any more
}

TEST(ConnectionDetector, NothingIsHeardOnAnUnpluggedPort) {
  ConnectionDetector d(kTimeout);
  const auto h = d.heard(Direction::West, us(5));
  EXPECT_FALSE(h.came_up);
  EXPECT_FALSE(h.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::West));
}

TEST(ConnectionDetector, AReplugMustBeHeardAgain) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  d.heard(Direction::East, us(0));
  d.physical_disconnect(Direction::East);
  d.physical_connect(Direction::East);
  EXPECT_FALSE(d.is_up(Direction::East));
  EXPECT_TRUE(d.heard(Direction::East, us(50)).came_up);
}

TEST(ConnectionDetector, RestartKeepsThePlugsAndForgetsLiveness) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  d.physical_connect(Direction::South);
  d.heard(Direction::North, us(0));
  d.restart();
  EXPECT_TRUE(d.is_physical(Direction::North));
  EXPECT_TRUE(d.is_physical(Direction::South));
  EXPECT_FALSE(d.is_up(Direction::North));
  // The old check chain died with the crash: the first message starts a new one.
  EXPECT_EQ(d.heard(Direction::North, us(400)).check_at, us(1400));
}

TEST(ConnectionDetector, AssumedUpPortsMustBeConfirmedWithinTheTimeout) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  d.physical_connect(Direction::West);
  const SimTime check = d.assume_up(us(2000));
  EXPECT_EQ(check, us(3000));
  EXPECT_TRUE(d.is_up(Direction::East));
  EXPECT_TRUE(d.is_up(Direction::West));
  EXPECT_FALSE(d.is_up(Direction::North));                                // not plugged in: not assumed
  EXPECT_FALSE(d.heard(Direction::West, us(2100)).check_at.has_value());  // chain already pending
  const auto down = run_checks(d, check, us(10'000));
  EXPECT_EQ(down[index(Direction::East)], us(3000));  // never confirmed
  EXPECT_EQ(down[index(Direction::West)], us(3100));
}

}  // namespace
}  // namespace afada
