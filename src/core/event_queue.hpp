// The simulated clock and its event queue. Events at equal times run in the order
// they were scheduled, so a run is a pure function of its inputs and seed.
#pragma once

#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "core/sim_time.hpp"

namespace afada {

class EventQueue {
 public:
  using Action = std::function<void()>;

  SimTime now() const { return now_; }
  // Schedules `action` at `at` (clamped to now: the past cannot be changed).
  void schedule_at(SimTime at, Action action);
  void schedule_after(SimDuration delay, Action action) { schedule_at(now_ + delay, std::move(action)); }

  // Runs every event with time <= `until` (including those they schedule), then sets
  // the clock to `until`.
  void run_until(SimTime until);
  // Runs the earliest event; false when none is left.
  bool run_next();

  std::size_t pending() const { return queue_.size(); }
  std::uint64_t executed() const { return executed_; }
  // Time of the earliest pending event, or `fallback` when none.
  SimTime next_time(SimTime fallback) const { return queue_.empty() ? fallback : queue_.top().at; }

 private:
  struct Event {
    SimTime at;
    std::uint64_t seq;
    Action action;
  };
  struct Later {
    bool operator()(const Event& a, const Event& b) const {
      return a.at != b.at ? a.at > b.at : a.seq > b.seq;
    }
  };

  std::priority_queue<Event, std::vector<Event>, Later> queue_;
  SimTime now_{0};
  std::uint64_t next_seq_ = 0;
  std::uint64_t executed_ = 0;
};

}  // namespace afada
