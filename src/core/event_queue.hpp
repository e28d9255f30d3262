// The simulated clock and its event queue. Events at equal times run in the order
// they were scheduled, so a run is a pure function of its inputs and seed.
//
// Two kinds of event share one order: closures (for scripted and one-off events)
// and typed events, two integers handed to an EventHandler, which cost no
// allocation (cell timers and message deliveries, millions per run).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/sim_time.hpp"

namespace afada {

class EventHandler {
 public:
  virtual void on_event(std::uint64_t a, std::uint64_t b) = 0;
  // The event (a, b) comes next: a handler whose state is cold may ask the memory for
  // it now, while the event before runs.
  virtual void prefetch(std::uint64_t /*a*/, std::uint64_t /*b*/) const {}

 protected:
  ~EventHandler() = default;
};

class EventQueue {
 public:
  using Action = std::function<void()>;

  SimTime now() const { return now_; }
  // Schedules `action` at `at` (clamped to now: the past cannot be changed).
  void schedule_at(SimTime at, Action action);
  void schedule_after(SimDuration delay, Action action) { schedule_at(now_ + delay, std::move(action)); }
  // Schedules handler.on_event(a, b) at `at`.
  void schedule_at(SimTime at, EventHandler& handler, std::uint64_t a, std::uint64_t b);

  // Runs every event with time <= `until` (including those they schedule), then sets
  // the clock to `until`.
  void run_until(SimTime until);
  // Runs the earliest event; false when none is left.
  bool run_next();

  std::size_t pending() const { return pending_; }
  std::uint64_t executed() const { return executed_; }
  // The handler of the earliest pending event (null: a closure, or none pending).
  const EventHandler* next_handler() const { return pending_ == 0 ? nullptr : front().handler; }
  // Time of the earliest pending event, or `fallback` when none.
  SimTime next_time(SimTime fallback) const { return pending_ == 0 ? fallback : front().at; }

 private:
  struct Event {
    SimTime at;
    std::uint64_t seq;
    EventHandler* handler;  // null: a closure, `a` is its slot in actions_
    std::uint64_t a;
    std::uint64_t b;
  };
  static bool earlier(const Event& x, const Event& y) { return x.at != y.at ? x.at < y.at : x.seq < y.seq; }
  // Events scheduled a fixed delay after now (a period, a fixed latency) come in
  // time order by themselves, as the clock never goes back: each such delay that
  // recurs gets a lane, a FIFO, and the queue is the merge of the lanes' heads and
  // a heap of the rest. The same (at, seq) order as one heap, at O(1) a push.
  struct Lane {
    SimDuration delay{0};
    std::vector<Event> events;
    std::size_t head = 0;  // events before it have run
    bool empty() const { return head == events.size(); }
  };
  static constexpr std::size_t kMaxLanes = 8;
  static constexpr std::uint32_t kLaneAfter = 64;  // pushes with one delay before it gets a lane
  static constexpr std::size_t kArity = 4;
  void push(Event e);
  void heap_push(Event e);
  Event heap_pop();
  const Event& front() const;  // the earliest; something must be pending
  Event pop();                 // the earliest; something must be pending
  void note_delay(SimDuration delay);

  std::vector<Event> heap_;  // 4-ary min-heap by (at, seq)
  std::vector<Lane> lanes_;
  // Delays seen going to the heap, and how often: one that recurs gets a lane.
  std::array<std::pair<SimDuration, std::uint32_t>, 2 * kMaxLanes> candidates_{};
  std::size_t pending_ = 0;
  // Where the earliest event is: kNoFront (not known), kHeapFront, or a lane index.
  static constexpr std::size_t kNoFront = ~std::size_t{0};
  static constexpr std::size_t kHeapFront = kNoFront - 1;
  mutable std::size_t front_ = kNoFront;
  std::vector<Action> actions_;
  std::vector<std::uint64_t> free_actions_;
  SimTime now_{0};
  std::uint64_t next_seq_ = 0;
  std::uint64_t executed_ = 0;
};

}  // namespace afada
