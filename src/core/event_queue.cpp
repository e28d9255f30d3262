#include "core/event_queue.hpp"

#include <algorithm>

namespace afada {

void EventQueue::schedule_at(SimTime at, Action action) {
  queue_.push(Event{std::max(at, now_), next_seq_++, std::move(action)});
}

bool EventQueue::run_next() {
  if (queue_.empty()) return false;
  // Move the action out before popping: it may schedule further events.
  Event e = std::move(const_cast<Event&>(queue_.top()));  // NOLINT: top() is only const for ordering
  queue_.pop();
  now_ = e.at;
  ++executed_;
  e.action();
  return true;
}

void EventQueue::run_until(SimTime until) {
  while (!queue_.empty() && queue_.top().at <= until) run_next();
  now_ = std::max(now_, until);
}

}  // namespace afada
