#include "worlds/world.hpp"

#include <algorithm>
#include <stdexcept>

namespace afada {

void World::remove_observer(WorldObserver& o) {
  if (notifying_) throw std::logic_error("World::remove_observer: not while the world notifies");
  observers_.erase(std::remove(observers_.begin(), observers_.end(), &o), observers_.end());
}

void World::notify(const Event& e) {
  queued_.push_back(e);
  if (notifying_) return;  // delivered by the loop below, after the current event
  notifying_ = true;
  for (std::size_t i = 0; i < queued_.size(); ++i) {
    const Event ev = queued_[i];  // copy: a callback may queue more and reallocate
    for (std::size_t k = 0; k < observers_.size(); ++k) {
      WorldObserver* o = observers_[k];
      switch (ev.kind) {
        case Event::Enter: o->on_enter(ev.vehicle, ev.a); break;
        case Event::Depart: o->on_depart(ev.vehicle, ev.a, ev.b); break;
        case Event::Arrive: o->on_arrive(ev.vehicle, ev.a, ev.b); break;
        case Event::Leave: o->on_leave(ev.vehicle, ev.a); break;
      }
    }
  }
  queued_.clear();
  notifying_ = false;
}

}  // namespace afada
