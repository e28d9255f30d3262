// ConnectionDetector: the two-stage detection (physical link, then heartbeats),
// timeout checks and their rescheduling, unplugging, reboot and corrupted belief.
#include <gtest/gtest.h>

#include "cells/connection_detector.hpp"

namespace afada {
namespace {

constexpr SimDuration kTimeout{1000};

SimTime us(std::int64_t n) { return SimTime{n}; }

TEST(ConnectionDetector, StartsWithNothingConnected) {
  const ConnectionDetector d(kTimeout);
  for (Direction p : kDirections) {
    EXPECT_FALSE(d.is_physical(p));
    EXPECT_FALSE(d.is_up(p));
  }
}

TEST(ConnectionDetector, PhysicalConnectAloneIsNotUp) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  EXPECT_TRUE(d.is_physical(Direction::East));
  EXPECT_FALSE(d.is_up(Direction::East));
  for (Direction p : {Direction::North, Direction::South, Direction::West}) {
    EXPECT_FALSE(d.is_physical(p));
    EXPECT_FALSE(d.is_up(p));
  }
}

TEST(ConnectionDetector, HeardBringsItUpAndAsksForACheck) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  const auto c = d.heard(Direction::North, us(250));
  EXPECT_TRUE(c.port_changed);
  ASSERT_TRUE(c.check_at.has_value());
  EXPECT_EQ(*c.check_at, us(1250));
  EXPECT_TRUE(d.is_up(Direction::North));
  EXPECT_FALSE(d.is_up(Direction::South));
}

TEST(ConnectionDetector, HeardAgainWhileCheckPendingChangesNothing) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  (void)d.heard(Direction::North, us(0));
  const auto c = d.heard(Direction::North, us(300));
  EXPECT_FALSE(c.port_changed);
  EXPECT_FALSE(c.check_at.has_value());  // one check in flight is enough
  EXPECT_TRUE(d.is_up(Direction::North));
}

TEST(ConnectionDetector, CheckBeforeTimeoutReschedulesFromLastHeard) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::West);
  const auto first = d.heard(Direction::West, us(100));
  ASSERT_EQ(first.check_at, us(1100));
  (void)d.heard(Direction::West, us(400));
  (void)d.heard(Direction::West, us(700));

  const auto c = d.check(Direction::West, us(1100));
  EXPECT_FALSE(c.port_changed);
  ASSERT_TRUE(c.check_at.has_value());
  EXPECT_EQ(*c.check_at, us(1700));  // last heard 700 + timeout
  EXPECT_TRUE(d.is_up(Direction::West));

  // Silence since 700: the rescheduled check takes it down.
  const auto down = d.check(Direction::West, us(1700));
  EXPECT_TRUE(down.port_changed);
  EXPECT_FALSE(down.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::West));
  EXPECT_TRUE(d.is_physical(Direction::West));  // still plugged in
}

TEST(ConnectionDetector, SilenceOfExactlyTheTimeoutTakesItDown) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::South);
  (void)d.heard(Direction::South, us(500));
  const auto almost = d.check(Direction::South, us(1499));
  EXPECT_FALSE(almost.port_changed);
  EXPECT_EQ(almost.check_at, us(1500));
  EXPECT_TRUE(d.is_up(Direction::South));
  const auto c = d.check(Direction::South, us(1500));
  EXPECT_TRUE(c.port_changed);
  EXPECT_FALSE(c.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::South));
}

TEST(ConnectionDetector, SilenceLongerThanTheTimeoutTakesItDown) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::South);
  (void)d.heard(Direction::South, us(0));
  const auto c = d.check(Direction::South, us(50'000));
  EXPECT_TRUE(c.port_changed);
  EXPECT_FALSE(d.is_up(Direction::South));
}

TEST(ConnectionDetector, HeardAfterGoingDownBringsItBackUpWithANewCheck) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  (void)d.heard(Direction::East, us(0));
  (void)d.check(Direction::East, us(1000));
  ASSERT_FALSE(d.is_up(Direction::East));
  const auto c = d.heard(Direction::East, us(3000));
  EXPECT_TRUE(c.port_changed);
  EXPECT_EQ(c.check_at, us(4000));
  EXPECT_TRUE(d.is_up(Direction::East));
}

TEST(ConnectionDetector, CheckOnADownPortDoesNothing) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  const auto c = d.check(Direction::East, us(5000));
  EXPECT_FALSE(c.port_changed);
  EXPECT_FALSE(c.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::East));
  const auto none = d.check(Direction::North, us(5000));  // never connected
  EXPECT_FALSE(none.port_changed);
  EXPECT_FALSE(none.check_at.has_value());
}

TEST(ConnectionDetector, PhysicalDisconnectTakesItDownAtOnce) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  (void)d.heard(Direction::North, us(10));
  EXPECT_TRUE(d.physical_disconnect(Direction::North));
  EXPECT_FALSE(d.is_up(Direction::North));
  EXPECT_FALSE(d.is_physical(Direction::North));
  // The check still in flight finds nothing to do.
  const auto c = d.check(Direction::North, us(1010));
  EXPECT_FALSE(c.port_changed);
  EXPECT_FALSE(c.check_at.has_value());
  // Unplugging again, or a port that was never up, reports no change.
  EXPECT_FALSE(d.physical_disconnect(Direction::North));
  d.physical_connect(Direction::East);
  EXPECT_FALSE(d.physical_disconnect(Direction::East));
  EXPECT_FALSE(d.is_physical(Direction::East));
}

TEST(ConnectionDetector, HeardOnANonPhysicalPortDoesNothing) {
  ConnectionDetector d(kTimeout);
  const auto c = d.heard(Direction::West, us(10));
  EXPECT_FALSE(c.port_changed);
  EXPECT_FALSE(c.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::West));
  EXPECT_FALSE(d.is_physical(Direction::West));

  // Nor after the link was unplugged.
  d.physical_connect(Direction::West);
  (void)d.heard(Direction::West, us(20));
  (void)d.physical_disconnect(Direction::West);
  const auto late = d.heard(Direction::West, us(30));
  EXPECT_FALSE(late.port_changed);
  EXPECT_FALSE(late.check_at.has_value());
  EXPECT_FALSE(d.is_up(Direction::West));
}

TEST(ConnectionDetector, ReplugNeedsToBeHeardAgain) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::South);
  (void)d.heard(Direction::South, us(0));
  (void)d.physical_disconnect(Direction::South);
  d.physical_connect(Direction::South);
  EXPECT_TRUE(d.is_physical(Direction::South));
  EXPECT_FALSE(d.is_up(Direction::South));
  const auto c = d.heard(Direction::South, us(200));
  EXPECT_TRUE(c.port_changed);
  EXPECT_EQ(c.check_at, us(1200));  // the unplug forgot the old pending check
}

TEST(ConnectionDetector, PortsAreIndependent) {
  ConnectionDetector d(kTimeout);
  for (Direction p : kDirections) d.physical_connect(p);
  (void)d.heard(Direction::North, us(0));
  (void)d.heard(Direction::South, us(600));
  (void)d.check(Direction::North, us(1000));
  EXPECT_FALSE(d.is_up(Direction::North));
  EXPECT_TRUE(d.is_up(Direction::South));
  EXPECT_FALSE(d.is_up(Direction::East));
  EXPECT_FALSE(d.is_up(Direction::West));
  EXPECT_TRUE(d.physical_disconnect(Direction::South));
  EXPECT_TRUE(d.is_physical(Direction::North));
  EXPECT_TRUE(d.is_physical(Direction::East));
}

TEST(ConnectionDetector, RestartKeepsPhysicalButForgetsUp) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::North);
  d.physical_connect(Direction::East);
  (void)d.heard(Direction::North, us(100));
  (void)d.heard(Direction::East, us(100));
  d.restart();
  EXPECT_TRUE(d.is_physical(Direction::North));
  EXPECT_TRUE(d.is_physical(Direction::East));
  EXPECT_FALSE(d.is_physical(Direction::South));
  for (Direction p : kDirections) EXPECT_FALSE(d.is_up(p));

  // Hearing again brings it up and, the pending-check state forgotten, asks for a
  // fresh check.
  const auto c = d.heard(Direction::North, us(5000));
  EXPECT_TRUE(c.port_changed);
  EXPECT_EQ(c.check_at, us(6000));
  EXPECT_TRUE(d.is_up(Direction::North));
  EXPECT_FALSE(d.is_up(Direction::East));
}

TEST(ConnectionDetector, AssumeUpRaisesPhysicalPortsOnly) {
  ConnectionDetector d(kTimeout);
  d.physical_connect(Direction::East);
  d.physical_connect(Direction::West);
  d.assume_up(us(2000));
  EXPECT_TRUE(d.is_up(Direction::East));
  EXPECT_TRUE(d.is_up(Direction::West));
  EXPECT_FALSE(d.is_up(Direction::North));
  EXPECT_FALSE(d.is_up(Direction::South));
  EXPECT_FALSE(d.is_physical(Direction::North));

  // Taken as heard at 2000: a check before 3000 reschedules, at 3000 it goes down.
  const auto early = d.check(Direction::East, us(2500));
  EXPECT_FALSE(early.port_changed);
  EXPECT_EQ(early.check_at, us(3000));
  const auto c = d.check(Direction::East, us(3000));
  EXPECT_TRUE(c.port_changed);
  EXPECT_FALSE(d.is_up(Direction::East));

  // Hearing on an assumed-up port is no change, and asks for no second check: the
  // caller of assume_up has scheduled one at now + timeout already.
  const auto h = d.heard(Direction::West, us(2100));
  EXPECT_FALSE(h.port_changed);
  EXPECT_FALSE(h.check_at.has_value());
  const auto later = d.check(Direction::West, us(3000));
  EXPECT_FALSE(later.port_changed);
  EXPECT_EQ(later.check_at, us(3100));
}

}  // namespace
}  // namespace afada
