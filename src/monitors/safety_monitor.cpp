#include "monitors/safety_monitor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

namespace afada {

SafetyMonitor::SafetyMonitor(const GridMap& map, const EventQueue& clock, FloorTruth floor)
    : map_(map), clock_(clock), floor_(std::move(floor)), holders_(map.slot_count()) {
  if (!floor_.has_cell) floor_.has_cell = [this](Position p) { return map_.has_cell(p); };
  if (!floor_.is_failed) floor_.is_failed = [](Position) { return false; };
}

const std::vector<VehicleId>& SafetyMonitor::holders(Position p) const {
  static const std::vector<VehicleId> kNobody;
  if (map_.inside(p)) return holders_[map_.id_of(p).value];
  const auto it = off_grid_.find(p);
  return it == off_grid_.end() ? kNobody : it->second;
}

std::vector<VehicleId>& SafetyMonitor::holders(Position p) {
  return map_.inside(p) ? holders_[map_.id_of(p).value] : off_grid_[p];
}

void SafetyMonitor::report(SafetyViolation::Kind k, VehicleId v, Position p, std::string what) {
  auto& list = k == SafetyViolation::Kind::FailedDuringMove ? faults_ : violations_;
  list.push_back({k, to_seconds(clock_.now()), v, p, std::move(what)});
}

void SafetyMonitor::hold(VehicleId v, Position p) {
  auto& h = holders(p);
  if (!h.empty()) {
    report(SafetyViolation::Kind::Collision, v, p,
           fmt::format("{} enters {} held by {}", to_string(v), to_string(p), to_string(h.front())));
  }
  h.push_back(v);
}

void SafetyMonitor::release(VehicleId v, Position p) {
  auto& h = holders(p);
  h.erase(std::remove(h.begin(), h.end(), v), h.end());
}

void SafetyMonitor::on_enter(VehicleId v, Position at) {
  if (!floor_.has_cell(at)) {
    report(SafetyViolation::Kind::IllegalMove, v, at,
           fmt::format("{} appears on {}, which is no cell", to_string(v), to_string(at)));
  } else if (floor_.is_failed(at)) {
    report(SafetyViolation::Kind::IntoFailedCell, v, at,
           fmt::format("{} appears on {}, which is failed", to_string(v), to_string(at)));
  }
  hold(v, at);
}

void SafetyMonitor::on_depart(VehicleId v, Position from, Position to) {
  const auto& here = holders(from);
  const bool adjacent = std::abs(from.x - to.x) + std::abs(from.y - to.y) == 1;
  Direction d = Direction::North;
  for (Direction c : kDirections) {
    if (step(from, c) == to) d = c;
  }
  if (std::find(here.begin(), here.end(), v) == here.end()) {
    report(SafetyViolation::Kind::IllegalMove, v, from,
           fmt::format("{} departs from {}, where it was not", to_string(v), to_string(from)));
  } else if (!adjacent || !floor_.has_cell(to)) {
    report(SafetyViolation::Kind::IllegalMove, v, to,
           fmt::format("{} moves {} -> {}: not to an adjacent cell", to_string(v), to_string(from), to_string(to)));
  } else if (!GridMap::move_allowed(map_.spec_for_added_cell(from), map_.spec_for_added_cell(to), d)) {
    report(SafetyViolation::Kind::IllegalMove, v, to,
           fmt::format("{} moves {} -> {} against the floor's one-way rules", to_string(v), to_string(from),
                       to_string(to)));
  } else if (floor_.is_failed(to)) {
    flagged_moves_.insert(v);
    report(SafetyViolation::Kind::IntoFailedCell, v, to,
           fmt::format("{} moves {} -> {}, which is failed", to_string(v), to_string(from), to_string(to)));
  }
  hold(v, to);  // a moving vehicle holds both ends of its move
}

void SafetyMonitor::on_arrive(VehicleId v, Position from, Position at) {
  release(v, from);
  // A cell may fail while a vehicle is on its way in (a scripted crash, say): a
  // fault of the floor under a move that started into a working cell, recorded
  // apart. A move already reported at its departure is not reported again.
  const bool reported = flagged_moves_.erase(v) != 0;
  if (!reported && floor_.has_cell(at) && floor_.is_failed(at)) {
    report(SafetyViolation::Kind::FailedDuringMove, v, at,
           fmt::format("{} arrives on {}, which failed during the move", to_string(v), to_string(at)));
  }
}

void SafetyMonitor::on_leave(VehicleId v, Position at) { release(v, at); }

std::size_t SafetyMonitor::count(SafetyViolation::Kind k) const {
  if (k == SafetyViolation::Kind::FailedDuringMove) return faults_.size();
  return static_cast<std::size_t>(
      std::count_if(violations_.begin(), violations_.end(), [k](const SafetyViolation& x) { return x.kind == k; }));
}

std::size_t SafetyMonitor::illegal_moves() const {
  return count(SafetyViolation::Kind::IllegalMove) + count(SafetyViolation::Kind::IntoFailedCell);
}

}  // namespace afada
