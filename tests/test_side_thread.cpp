// SideThread: the two jobs of a hand-over both run, every time, and whatever
// either throws reaches the caller (the SUMO world's steps rely on both).
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/side_thread.hpp"

namespace afada {
namespace {

TEST(SideThread, RunsBothJobsOnTwoThreadsEveryTime) {
  SideThread side;
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<int> a, b;  // each written by one job only
  for (int i = 0; i < 20000; ++i) {
    bool other_thread = false;
    side.run(
        [&] {
          a.push_back(i);
          other_thread = std::this_thread::get_id() != caller;
        },
        [&] { b.push_back(i); });
    ASSERT_TRUE(other_thread);
    // The side job's writes are visible here, once run returns.
    ASSERT_EQ(a.size(), static_cast<std::size_t>(i + 1));
    ASSERT_EQ(a.back(), i);
  }
  EXPECT_EQ(b.size(), a.size());
  EXPECT_EQ(side.jobs(), 20000U);
}

// Past the spin, both threads sleep on the futex and must still be woken.
TEST(SideThread, WakesFromSleepOnBothSides) {
  SideThread side;
  int done = 0;
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the side thread is asleep by now
    side.run([] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }, [&] { ++done; });
  }
  EXPECT_EQ(done, 3);
  EXPECT_GE(side.busy_s(), 0.05);
}

TEST(SideThread, PassesOnWhatEitherJobThrows) {
  SideThread side;
  bool ran = false;
  EXPECT_THROW(side.run([] { throw std::logic_error("side"); }, [&] { ran = true; }), std::logic_error);
  EXPECT_TRUE(ran);  // the caller's job still ran
  bool side_ran = false;
  EXPECT_THROW(side.run([&] { side_ran = true; }, [] { throw std::runtime_error("here"); }), std::runtime_error);
  EXPECT_TRUE(side_ran);  // and the side's finished before the throw
  try {
    side.run([] { throw std::logic_error("side"); }, [] { throw std::runtime_error("here"); });
    FAIL() << "nothing thrown";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "here");  // the caller's own first
  }
  int side_after = 0, here_after = 0;
  side.run([&] { ++side_after; }, [&] { ++here_after; });  // still usable
  EXPECT_EQ(side_after + here_after, 2);
}

}  // namespace
}  // namespace afada
