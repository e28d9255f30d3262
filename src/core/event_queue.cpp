#include "core/event_queue.hpp"

#include <algorithm>

namespace afada {

// A 4-ary min-heap by (at, seq): half the depth of a binary heap, and a node's
// children share a cache line or two. (at, seq) is a strict total order, so events
// come out in exactly the order of any other correct heap.
void EventQueue::heap_push(Event e) {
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

EventQueue::Event EventQueue::heap_pop() {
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

// An event a lane's delay after now goes to the back of that lane: it is not
// earlier than the lane's last event, scheduled at an earlier or equal now with a
// smaller seq. Anything else goes to the heap.
void EventQueue::push(Event e) {
  ++pending_;
  front_ = kNoFront;
  const SimDuration delay = e.at - now_;
  for (Lane& lane : lanes_) {
    if (lane.delay == delay) {
      lane.events.push_back(e);
      return;
    }
  }
  heap_push(e);
  note_delay(delay);
}

void EventQueue::note_delay(SimDuration delay) {
  if (lanes_.size() == kMaxLanes || delay <= SimDuration{0}) return;
  auto* least = &candidates_[0];
  for (auto& c : candidates_) {
    if (c.second > 0 && c.first == delay) {
      if (++c.second == kLaneAfter) {
        lanes_.push_back(Lane{delay, {}, 0});
        c = {SimDuration{0}, 0};
      }
      return;
    }
    if (c.second < least->second) least = &c;
  }
  *least = {delay, 1};  // a new candidate takes the place of the least seen
}

const EventQueue::Event& EventQueue::front() const {
  if (front_ == kNoFront) {
    front_ = heap_.empty() ? kNoFront : kHeapFront;
    const Event* best = heap_.empty() ? nullptr : &heap_.front();
    for (std::size_t i = 0; i < lanes_.size(); ++i) {
      const Lane& lane = lanes_[i];
      if (lane.empty()) continue;
      const Event& head = lane.events[lane.head];
      if (best == nullptr || earlier(head, *best)) {
        best = &head;
        front_ = i;
      }
    }
  }
  return front_ == kHeapFront ? heap_.front() : lanes_[front_].events[lanes_[front_].head];
}

EventQueue::Event EventQueue::pop() {
  front();
  const std::size_t from = front_;
  front_ = kNoFront;
  --pending_;
  if (from == kHeapFront) return heap_pop();
  Lane& lane = lanes_[from];
  const Event e = lane.events[lane.head++];
  if (lane.empty()) {
    lane.events.clear();
    lane.head = 0;
  } else if (lane.head >= 4096 && 2 * lane.head >= lane.events.size()) {  // drop what has run
    lane.events.erase(lane.events.begin(), lane.events.begin() + static_cast<std::ptrdiff_t>(lane.head));
    lane.head = 0;
  }
  return e;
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
  if (pending_ == 0) return false;
  const Event e = pop();
  now_ = e.at;
  ++executed_;
  // The handler of the next event may fetch its state while this one runs.
  if (pending_ != 0) {
    const Event& n = front();
    if (n.handler != nullptr) n.handler->prefetch(n.a, n.b);
  }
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
  while (pending_ != 0 && front().at <= until) run_next();
  now_ = std::max(now_, until);
}

}  // namespace afada
