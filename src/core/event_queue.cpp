#include "core/event_queue.hpp"

#include <algorithm>

namespace afada {

// A 4-ary min-heap by (at, seq): half the depth of a binary heap, and a node's
// children share a cache line or two. (at, seq) is a strict total order, so events
// come out in exactly the order of any other correct heap.
void EventQueue::push(Event e) {
  std::size_t i = heap_.size();
  heap_.push_back(e);
  while (i > 0) {
    const std::size_t parent = (i - 1) / kArity;
    if (!earlier(e, heap_[parent])) break;
    heap_[i] = heap_[parent];
    i = parent;
  }
  heap_[i] = e;
}

EventQueue::Event EventQueue::pop() {
  const Event top = heap_.front();
  const Event last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) return top;
  std::size_t i = 0;
  for (;;) {
    const std::size_t first = kArity * i + 1;
    if (first >= n) break;
    std::size_t best = first;
    const std::size_t end = std::min(first + kArity, n);
    for (std::size_t c = first + 1; c < end; ++c) {
      if (earlier(heap_[c], heap_[best])) best = c;
    }
    if (!earlier(heap_[best], last)) break;
    heap_[i] = heap_[best];
    i = best;
  }
  heap_[i] = last;
  return top;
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
  const Event e = pop();
  now_ = e.at;
  ++executed_;
  // The handler of the next event may fetch its state while this one runs.
  if (!heap_.empty() && heap_.front().handler != nullptr)
    heap_.front().handler->prefetch(heap_.front().a, heap_.front().b);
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
