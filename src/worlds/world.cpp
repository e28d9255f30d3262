#include "worlds/world.hpp"

#include <fmt/format.h>

namespace afada {

void World::notify_enter(VehicleId v, Position at) {
  for (WorldObserver* o : observers_) o->on_enter(v, at);
}
void World::notify_depart(VehicleId v, Position from, Position to) {
  for (WorldObserver* o : observers_) o->on_depart(v, from, to);
}
void World::notify_arrive(VehicleId v, Position from, Position at) {
  for (WorldObserver* o : observers_) o->on_arrive(v, from, at);
}
void World::notify_leave(VehicleId v, Position at) {
  for (WorldObserver* o : observers_) o->on_leave(v, at);
}

std::string to_string(VehicleId v) { return fmt::format("v{}", v.value); }

}  // namespace afada
