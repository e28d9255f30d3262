#include "worlds/grid_world.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace afada {

GridWorld::GridWorld(EventQueue& queue, const GridWorldParams& params)
    : queue_(queue), params_(params), rng_(params.seed, StreamPurpose::MoveJitter) {
  if (!(params.move_duration_s > 0.0) || params.move_jitter_s < 0.0) {
    throw std::invalid_argument("GridWorld: the move duration must be > 0 and the jitter >= 0");
  }
}

GridWorld::Vehicle& GridWorld::must_find(VehicleId v, const char* what) {
  if (v.value >= vehicles_.size() || !vehicles_[v.value].present) {
    throw std::logic_error(fmt::format("GridWorld::{}: {} is not in the world", what, to_string(v)));
  }
  return vehicles_[v.value];
}

void GridWorld::enter(VehicleId v, Position at) {
  if (v.value >= vehicles_.size()) vehicles_.resize(v.value + 1);
  Vehicle& s = vehicles_[v.value];
  if (s.present) throw std::logic_error(fmt::format("GridWorld::enter: {} is already in the world", to_string(v)));
  s.present = true;
  s.pose = {at, std::nullopt};
  ++count_;
  notify_enter(v, at);
}

void GridWorld::start_move(VehicleId v, Direction d) {
  Vehicle& s = must_find(v, "start_move");
  if (s.pose.moving()) throw std::logic_error(fmt::format("GridWorld::start_move: {} is already moving", to_string(v)));
  const Position from = s.pose.at;
  const Position to = step(from, d);
  s.pose.to = to;
  ++s.move_serial;
  ++moves_;
  double duration = params_.duration_of ? params_.duration_of(from, to) : params_.move_duration_s;
  if (!(duration > 0.0)) throw std::invalid_argument("GridWorld: a move must take a positive time");
  if (params_.move_jitter_s > 0.0) duration += rng_.uniform(0.0, params_.move_jitter_s);
  queue_.schedule_at(queue_.now() + from_seconds(duration), *this, v.value, s.move_serial);
  notify_depart(v, from, to);
}

void GridWorld::on_event(std::uint64_t a, std::uint64_t b) {
  Vehicle& s = vehicles_[a];
  if (!s.present || s.move_serial != b || !s.pose.moving()) return;
  const Position from = s.pose.at;
  s.pose = {*s.pose.to, std::nullopt};
  notify_arrive(VehicleId{static_cast<std::uint32_t>(a)}, from, s.pose.at);
}

void GridWorld::leave(VehicleId v) {
  Vehicle& s = must_find(v, "leave");
  if (s.pose.moving()) throw std::logic_error(fmt::format("GridWorld::leave: {} is still moving", to_string(v)));
  s.present = false;
  --count_;
  notify_leave(v, s.pose.at);
}

std::optional<VehiclePose> GridWorld::pose(VehicleId v) const {
  if (v.value >= vehicles_.size() || !vehicles_[v.value].present) return std::nullopt;
  return vehicles_[v.value].pose;
}

}  // namespace afada
