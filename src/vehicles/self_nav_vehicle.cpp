#include "vehicles/self_nav_vehicle.hpp"

#include <stdexcept>

#include "core/topology.hpp"

namespace afada {

SelfNavVehicle::SelfNavVehicle(VehicleId id, const GridMap& map, World& world, EventQueue& queue, FloorTruth sight,
                               std::vector<Position> destinations, const SelfNavParams& params)
    : id_(id),
      map_(map),
      world_(world),
      queue_(queue),
      sight_(std::move(sight)),
      destinations_(std::move(destinations)),
      params_(params) {
  if (!sight_.has_cell) sight_.has_cell = [this](Position p) { return map_.has_cell(p); };
  if (!sight_.is_failed) sight_.is_failed = [](Position) { return false; };
}

void SelfNavVehicle::start(Position at) {
  at_ = at;
  world_.enter(id_, at);
  queue_.schedule_at(queue_.now(), [this] { act(); });
}

void SelfNavVehicle::on_arrive(VehicleId v, Position /*from*/, Position at) {
  if (v != id_) return;
  at_ = at;
  ++steps_;
  // Act in an event of its own, after every observer has heard of the arrival.
  queue_.schedule_at(queue_.now(), [this] { act(); });
}

// What it can see: the four adjacent cells.
void SelfNavVehicle::look_around() {
  for (Direction d : kDirections) {
    const Position n = step(at_, d);
    if (!map_.has_cell(n)) continue;
    if (sight_.has_cell(n) && !sight_.is_failed(n)) {
      believed_failed_.erase(n);
    } else {
      believed_failed_.insert(n);
    }
  }
}

std::vector<CellId> SelfNavVehicle::plan() {
  ++plans_;
  std::vector<bool> usable(map_.slot_count(), false);
  for (std::uint32_t v = 0; v < map_.slot_count(); ++v) {
    const Position p = map_.position_of(CellId{v});
    usable[v] = map_.has_cell(p) && believed_failed_.count(p) == 0;
  }
  usable[map_.id_of(at_).value] = true;
  auto path = Topology(map_, usable).shortest_path(map_.id_of(at_), map_.id_of(destinations_[next_destination_]));
  if (!path.empty()) path.erase(path.begin());  // drop the cell it stands on
  return path;
}

void SelfNavVehicle::act() {
  while (!done() && at_ == destinations_[next_destination_]) ++next_destination_;
  if (done()) {
    if (!done_at_s_) done_at_s_ = to_seconds(queue_.now());
    return;
  }
  look_around();
  const bool blocked = !path_.empty() && believed_failed_.count(map_.position_of(path_.front())) != 0;
  if (path_.empty() || blocked) {
    path_ = plan();
    if (path_.empty()) {
      // Its beliefs leave no way: forget what it cannot see now, and try again.
      std::set<Position> seen;
      for (Direction d : kDirections) {
        if (believed_failed_.count(step(at_, d)) != 0) seen.insert(step(at_, d));
      }
      believed_failed_.swap(seen);
      path_ = plan();
    }
  }
  if (path_.empty()) {  // blocked by failures it sees right now: wait and look again
    queue_.schedule_at(queue_.now() + from_seconds(params_.wait_s), [this] { act(); });
    return;
  }
  const Position next = map_.position_of(path_.front());
  path_.erase(path_.begin());
  for (Direction d : kDirections) {
    if (step(at_, d) == next) {
      world_.start_move(id_, d);
      return;
    }
  }
  throw std::logic_error("SelfNavVehicle: the planned next cell is not adjacent");
}

}  // namespace afada
