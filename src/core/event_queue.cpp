#include "core/event_queue.hpp"

#include <algorithm>

namespace afada {

void EventQueue::push(Event e) {
  heap_.push_back(e);
  std::push_heap(heap_.begin(), heap_.end(), later);
}

void EventQueue::schedule_at(SimTime at, Action action) {
  std::uint64_t slot = 0;
  if (free_actions_.empty()) {
    slot = actions_.size();
    actions_.push_back(std::move(action));
  } else {
    slot = free_actions_.back();
    free_actions_.pop_back();
    actions_[slot] = std::move(action);
  }
  push({std::max(at, now_), next_seq_++, nullptr, slot, 0});
}

void EventQueue::schedule_at(SimTime at, EventHandler& handler, std::uint64_t a, std::uint64_t b) {
  push({std::max(at, now_), next_seq_++, &handler, a, b});
}

bool EventQueue::run_next() {
  if (heap_.empty()) return false;
  std::pop_heap(heap_.begin(), heap_.end(), later);
  const Event e = heap_.back();
  heap_.pop_back();
  now_ = e.at;
  ++executed_;
  if (e.handler != nullptr) {
    e.handler->on_event(e.a, e.b);
  } else {
    // Move the action out first: it may schedule further events (and reuse slots).
    Action action = std::move(actions_[e.a]);
    actions_[e.a] = nullptr;
    free_actions_.push_back(e.a);
    action();
  }
  return true;
}

void EventQueue::run_until(SimTime until) {
  while (!heap_.empty() && heap_.front().at <= until) run_next();
  now_ = std::max(now_, until);
}

}  // namespace afada
