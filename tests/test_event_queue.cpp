// EventQueue: time order, FIFO among equal times, events scheduling events,
// run_until's bound and clock, clamping of past times, and the counters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/event_queue.hpp"

namespace afada {
namespace {

SimTime us(std::int64_t n) { return SimTime{n}; }

TEST(EventQueue, StartsEmptyAtZero) {
  EventQueue q;
  EXPECT_EQ(q.now(), us(0));
  EXPECT_EQ(q.pending(), 0U);
  EXPECT_EQ(q.executed(), 0U);
  EXPECT_EQ(q.next_time(us(-7)), us(-7));
  EXPECT_FALSE(q.run_next());
  EXPECT_EQ(q.executed(), 0U);
}

TEST(EventQueue, RunsInTimeOrder) {
  EventQueue q;
  std::vector<std::int64_t> seen;
  std::vector<std::int64_t> clock;
  for (std::int64_t t : {30, 10, 50, 20, 40}) {
    q.schedule_at(us(t), [&, t] {
      seen.push_back(t);
      clock.push_back(q.now().count());
    });
  }
  EXPECT_EQ(q.pending(), 5U);
  EXPECT_EQ(q.next_time(us(0)), us(10));
  while (q.run_next()) {
  }
  EXPECT_EQ(seen, (std::vector<std::int64_t>{10, 20, 30, 40, 50}));
  EXPECT_EQ(clock, seen);  // now() is the event's time while it runs
  EXPECT_EQ(q.now(), us(50));
  EXPECT_EQ(q.executed(), 5U);
  EXPECT_EQ(q.pending(), 0U);
}

TEST(EventQueue, EqualTimesRunInSchedulingOrder) {
  EventQueue q;
  std::vector<int> seen;
  for (int i = 0; i < 200; ++i) q.schedule_at(us(100), [&seen, i] { seen.push_back(i); });
  q.run_until(us(100));
  ASSERT_EQ(seen.size(), 200U);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], i);
}

TEST(EventQueue, TieBreakIsFifoWhenInterleavedWithOtherTimes) {
  EventQueue q;
  std::string order;
  q.schedule_at(us(20), [&] { order += 'a'; });
  q.schedule_at(us(10), [&] { order += 'b'; });
  q.schedule_at(us(20), [&] { order += 'c'; });
  q.schedule_at(us(10), [&] { order += 'd'; });
  q.schedule_at(us(20), [&] { order += 'e'; });
  q.schedule_at(us(5), [&] { order += 'f'; });
  q.run_until(us(1000));
  EXPECT_EQ(order, "fbdace");
}

TEST(EventQueue, SameInputsSameOrder) {
  auto run = [] {
    EventQueue q;
    std::vector<int> seen;
    for (int i = 0; i < 300; ++i) {
      q.schedule_at(us((i * 37) % 11), [&seen, &q, i] {
        seen.push_back(i);
        if (i % 3 == 0) q.schedule_after(us(i % 4), [&seen, i] { seen.push_back(1000 + i); });
      });
    }
    q.run_until(us(100));
    return seen;
  };
  const auto a = run();
  EXPECT_EQ(a.size(), 400U);
  EXPECT_EQ(a, run());
}

TEST(EventQueue, EventsScheduledFromInsideEvents) {
  EventQueue q;
  std::string order;
  q.schedule_at(us(10), [&] {
    order += 'A';
    q.schedule_after(us(5), [&] { order += 'D'; });  // at 15
    q.schedule_at(us(10), [&] { order += 'C'; });    // same time: after B, which was scheduled first
    q.schedule_after(us(0), [&] { order += 'c'; });  // also 10, after C
  });
  q.schedule_at(us(10), [&] { order += 'B'; });
  q.schedule_at(us(12), [&] { order += 'x'; });
  q.run_until(us(20));
  EXPECT_EQ(order, "ABCcxD");
  EXPECT_EQ(q.executed(), 6U);
  EXPECT_EQ(q.now(), us(20));
}

TEST(EventQueue, ChainsRunWithinTheBound) {
  EventQueue q;
  std::vector<std::int64_t> times;
  std::function<void()> tick = [&] {
    times.push_back(q.now().count());
    q.schedule_after(us(5), tick);
  };
  q.schedule_at(us(5), tick);
  q.run_until(us(50));
  std::vector<std::int64_t> expect;
  for (std::int64_t t = 5; t <= 50; t += 5) expect.push_back(t);
  EXPECT_EQ(times, expect);
  EXPECT_EQ(q.executed(), 10U);
  EXPECT_EQ(q.pending(), 1U);
  EXPECT_EQ(q.next_time(us(0)), us(55));
  EXPECT_EQ(q.now(), us(50));
}

TEST(EventQueue, RunUntilStopsAtTheBoundAndSetsNow) {
  EventQueue q;
  std::vector<std::int64_t> seen;
  for (std::int64_t t : {10, 20, 21, 30}) q.schedule_at(us(t), [&seen, t] { seen.push_back(t); });

  q.run_until(us(20));  // inclusive
  EXPECT_EQ(seen, (std::vector<std::int64_t>{10, 20}));
  EXPECT_EQ(q.now(), us(20));
  EXPECT_EQ(q.pending(), 2U);
  EXPECT_EQ(q.executed(), 2U);

  q.run_until(us(20));  // nothing new
  EXPECT_EQ(q.executed(), 2U);

  q.run_until(us(25));
  EXPECT_EQ(seen, (std::vector<std::int64_t>{10, 20, 21}));
  EXPECT_EQ(q.now(), us(25));  // advanced to the bound, not to the last event

  q.run_until(us(29));
  EXPECT_EQ(q.now(), us(29));
  EXPECT_EQ(q.executed(), 3U);
  EXPECT_EQ(q.pending(), 1U);

  q.run_until(us(1000));
  EXPECT_EQ(seen.back(), 30);
  EXPECT_EQ(q.now(), us(1000));
  EXPECT_EQ(q.pending(), 0U);
}

TEST(EventQueue, RunUntilOnEmptyQueueAdvancesClock) {
  EventQueue q;
  q.run_until(us(123));
  EXPECT_EQ(q.now(), us(123));
  EXPECT_EQ(q.executed(), 0U);
}

TEST(EventQueue, RunUntilNeverMovesTheClockBack) {
  EventQueue q;
  q.run_until(us(100));
  bool ran = false;
  q.schedule_at(us(150), [&] { ran = true; });
  q.run_until(us(40));
  EXPECT_EQ(q.now(), us(100));
  EXPECT_FALSE(ran);
  EXPECT_EQ(q.pending(), 1U);
}

TEST(EventQueue, SchedulingInThePastClampsToNow) {
  EventQueue q;
  q.run_until(us(100));
  std::vector<std::string> seen;
  std::vector<std::int64_t> at;
  q.schedule_at(us(100), [&] {
    seen.emplace_back("now");
    at.push_back(q.now().count());
  });
  q.schedule_at(us(3), [&] {
    seen.emplace_back("past");
    at.push_back(q.now().count());
  });
  q.schedule_after(us(-50), [&] {
    seen.emplace_back("negative delay");
    at.push_back(q.now().count());
  });
  EXPECT_EQ(q.next_time(us(0)), us(100));
  q.schedule_at(us(101), [&] {
    seen.emplace_back("later");
    at.push_back(q.now().count());
  });
  q.run_until(us(100));
  // The clamped events are at now and keep their scheduling order.
  EXPECT_EQ(seen, (std::vector<std::string>{"now", "past", "negative delay"}));
  EXPECT_EQ(at, (std::vector<std::int64_t>{100, 100, 100}));
  EXPECT_EQ(q.now(), us(100));
  EXPECT_EQ(q.pending(), 1U);
}

TEST(EventQueue, PastEventsScheduledInsideAnEventRunAtItsTime) {
  EventQueue q;
  std::vector<std::int64_t> at;
  q.schedule_at(us(40), [&] { q.schedule_at(us(10), [&] { at.push_back(q.now().count()); }); });
  q.run_until(us(100));
  EXPECT_EQ(at, (std::vector<std::int64_t>{40}));
}

TEST(EventQueue, RunNextAdvancesOneEventAtATime) {
  EventQueue q;
  int count = 0;
  q.schedule_at(us(7), [&] { ++count; });
  q.schedule_at(us(3), [&] { ++count; });
  EXPECT_TRUE(q.run_next());
  EXPECT_EQ(q.now(), us(3));
  EXPECT_EQ(count, 1);
  EXPECT_EQ(q.pending(), 1U);
  EXPECT_EQ(q.executed(), 1U);
  EXPECT_TRUE(q.run_next());
  EXPECT_EQ(q.now(), us(7));
  EXPECT_EQ(q.executed(), 2U);
  EXPECT_FALSE(q.run_next());
  EXPECT_EQ(q.now(), us(7));
  EXPECT_EQ(q.executed(), 2U);
}

TEST(EventQueue, ScheduleAfterIsRelativeToNow) {
  EventQueue q;
  q.run_until(us(1000));
  std::int64_t when = -1;
  q.schedule_after(from_seconds(0.25), [&] { when = q.now().count(); });
  EXPECT_EQ(q.next_time(us(0)), us(251000));
  q.run_until(us(1000000));
  EXPECT_EQ(when, 251000);
}

TEST(EventQueue, ActionIsDestroyedOnlyAfterItRan) {
  // An action that holds state and schedules more work from inside itself.
  EventQueue q;
  auto counter = std::make_shared<int>(0);
  q.schedule_at(us(1), [counter, &q] {
    ++*counter;
    q.schedule_at(us(2), [counter] { ++*counter; });
    ++*counter;
  });
  q.run_until(us(5));
  EXPECT_EQ(*counter, 3);
  EXPECT_EQ(counter.use_count(), 1);  // the queue released both actions
}

// The queue against a plain sorted list of (time, scheduling order): random
// delays from microseconds to hours, fixed delays that recur (the queue's lanes),
// equal times, events that schedule events,
// run_until windows that jump the clock over empty stretches, and clamped past
// times. Same order, same clocks.
TEST(EventQueue, GivesExactlyTheOrderOfASortedList) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    const auto delay = [&rng]() -> std::int64_t {
      switch (rng() % 9) {
        case 6: return 2'000'000;  // fixed delays, as periods and latencies are: they get lanes
        case 7: return 5'000;
        case 8: return 3'000'000;
        case 0: return 0;
        case 1: return static_cast<std::int64_t>(rng() % 50);                  // same bucket
        case 2: return static_cast<std::int64_t>(rng() % 5'000'000);           // seconds
        case 3: return 4'190'000 + static_cast<std::int64_t>(rng() % 20'000);  // a narrow band
        case 4: return static_cast<std::int64_t>(rng() % 3'600'000'000LL);     // an hour
        default: return -static_cast<std::int64_t>(rng() % 1000);              // the past: now
      }
    };
    EventQueue q;
    std::vector<std::pair<std::int64_t, int>> seen;
    std::vector<std::pair<std::int64_t, int>> pending;  // the reference: (time, id), id = scheduling order
    int next_id = 0;
    std::function<void(std::int64_t)> add = [&](std::int64_t at) {
      const std::int64_t t = std::max(at, q.now().count());
      const int id = next_id++;
      pending.emplace_back(t, id);
      q.schedule_at(us(t), [&, id, t] {
        seen.emplace_back(q.now().count(), id);
        EXPECT_EQ(q.now().count(), t);
        if (rng() % 3 == 0 && next_id < 3000) add(q.now().count() + delay());
      });
    };
    for (int i = 0; i < 500; ++i) add(delay());
    for (std::int64_t until = 0; until < 8'000'000'000LL; until += static_cast<std::int64_t>(rng() % 900'000'000)) {
      q.run_until(us(until));
      EXPECT_EQ(q.now().count(), until);
      if (!seen.empty()) {
        EXPECT_LE(seen.back().first, until);
      }
    }
    q.run_until(us(9'000'000'000LL));
    std::sort(pending.begin(), pending.end());  // the reference: by time, then scheduling order
    ASSERT_EQ(seen, pending) << "seed " << seed;
    EXPECT_EQ(q.pending(), 0U);
  }
}

}  // namespace
}  // namespace afada
