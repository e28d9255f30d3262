// Physical safety, checked from what the world reports and nothing else (never the
// protocol's reservations): no cell ever holds two vehicles, a moving vehicle
// holding both ends of its move; moves go only between adjacent cells of the floor,
// in a direction the floor allows, and never start into a failed cell. A cell that
// fails under a vehicle already on its way onto it (a scripted crash) is a physical
// fault no protocol can prevent: it is recorded apart, not as a violation.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/event_queue.hpp"
#include "core/grid_map.hpp"
#include "worlds/floor_truth.hpp"
#include "worlds/world.hpp"

namespace afada {

struct SafetyViolation {
  enum class Kind {
    Collision,       // a second vehicle on a held cell
    IllegalMove,     // not to an adjacent cell of the floor, against its exits, or from elsewhere
    IntoFailedCell,  // onto a cell that is failed (or crashed) at that moment
    // Not a violation (faults() only): the cell failed while the vehicle was on its
    // way onto it, after the move had started into a working cell.
    FailedDuringMove,
  };
  Kind kind;
  double t_s;
  VehicleId vehicle;
  Position cell;
  std::string what;  // for a person: "v2 enters (3,4) held by v1"
};

class SafetyMonitor final : public WorldObserver {
 public:
  // `floor` defaults to the map's cells, none failed.
  SafetyMonitor(const GridMap& map, const EventQueue& clock, FloorTruth floor = {});

  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

  // Whether a vehicle holds the cell now (stands on it, or moves to or from it).
  bool held(Position p) const { return !holders(p).empty(); }
  // The first vehicle holding the cell, if any.
  std::optional<VehicleId> holder(Position p) const {
    const auto& h = holders(p);
    return h.empty() ? std::nullopt : std::optional<VehicleId>(h.front());
  }

  // Collisions and illegal moves, in the order they happened.
  const std::vector<SafetyViolation>& violations() const { return violations_; }
  // Moves onto a cell that failed during the move (Kind::FailedDuringMove).
  const std::vector<SafetyViolation>& faults() const { return faults_; }
  std::size_t count(SafetyViolation::Kind k) const;
  std::size_t collisions() const { return count(SafetyViolation::Kind::Collision); }
  std::size_t illegal_moves() const;  // IllegalMove and IntoFailedCell
  std::size_t failed_during_move() const { return faults_.size(); }

 private:
  void hold(VehicleId v, Position p);
  void release(VehicleId v, Position p);
  void report(SafetyViolation::Kind k, VehicleId v, Position p, std::string what);
  const std::vector<VehicleId>& holders(Position p) const;
  std::vector<VehicleId>& holders(Position p);

  const GridMap& map_;
  const EventQueue& clock_;
  FloorTruth floor_;
  std::vector<std::vector<VehicleId>> holders_;          // who holds each grid slot
  std::map<Position, std::vector<VehicleId>> off_grid_;  // vehicles driven off the grid
  std::vector<SafetyViolation> violations_;
  std::vector<SafetyViolation> faults_;
  std::set<VehicleId> flagged_moves_;  // moves reported as into a failed cell at departure
};

}  // namespace afada
