// The paper's self-navigation baseline (§V-B): a vehicle with the full map that
// never talks to cells. It sees a failed cell only when adjacent to it, plans a
// shortest path over the cells it does not believe failed (Boost.Graph BFS), and
// replans when the next cell of its path turns out to be failed.
//
// What it remembers: a cell it saw failed stays "believed failed" until it sees it
// correct again. When its beliefs leave no path, it forgets every belief about a
// cell it cannot see now and plans again (a failure seen long ago may have
// recovered), so it never waits while a path exists. Only if the failures it sees
// right now block every route does it wait, looking again every `wait_s`. (Between
// two failures out of each other's sight it may so walk back and forth, looking,
// until one recovers.) It knows nothing of other vehicles: it is the paper's
// single-robot baseline.
#pragma once

#include <optional>
#include <set>
#include <vector>

#include "core/event_queue.hpp"
#include "core/grid_map.hpp"
#include "worlds/floor_truth.hpp"
#include "worlds/world.hpp"

namespace afada {

struct SelfNavParams {
  double wait_s = 1.0;  // how often a blocked vehicle looks again
};

class SelfNavVehicle final : public WorldObserver {
 public:
  // `sight` tells whether an adjacent cell is there and failed (physical truth).
  // `destinations` are visited in order (e.g. s, g, s, g for two round trips).
  SelfNavVehicle(VehicleId id, const GridMap& map, World& world, EventQueue& queue, FloorTruth sight,
                 std::vector<Position> destinations, const SelfNavParams& params = {});

  // Enters the world at `at` and sets off.
  void start(Position at);

  void on_arrive(VehicleId v, Position from, Position at) override;

  bool done() const { return next_destination_ >= destinations_.size(); }
  std::size_t destinations_left() const { return destinations_.size() - next_destination_; }
  std::uint64_t steps() const { return steps_; }
  std::optional<double> done_at_s() const { return done_at_s_; }
  // Shortest-path computations, the first one of each trip included.
  std::uint64_t plans() const { return plans_; }

 private:
  void act();
  void look_around();
  std::vector<CellId> plan();

  VehicleId id_;
  const GridMap& map_;
  World& world_;
  EventQueue& queue_;
  FloorTruth sight_;
  std::vector<Position> destinations_;
  SelfNavParams params_;

  Position at_;
  std::size_t next_destination_ = 0;
  std::set<Position> believed_failed_;
  std::vector<CellId> path_;  // planned cells ahead, next first
  std::uint64_t steps_ = 0;
  std::uint64_t plans_ = 0;
  std::optional<double> done_at_s_;
};

}  // namespace afada
