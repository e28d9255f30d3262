// The built-in world for fast experiments and tests: a vehicle crosses from one
// cell centre to the next in a fixed time (plus optional uniform jitter), with no
// kinematics beyond that.
#pragma once

#include <functional>
#include <vector>

#include "core/event_queue.hpp"
#include "core/rng.hpp"
#include "worlds/world.hpp"

namespace afada {

struct GridWorldParams {
  // Seconds from one cell centre to the next. 1 s is the order of the paper's
  // prototype (a Zumo robot line-tracing across a 16 cm cell); an assumption.
  double move_duration_s = 1.0;
  double move_jitter_s = 0.0;  // extra time per move, uniform in [0, jitter]
  std::uint64_t seed = 1;      // for the jitter
  // Per-move durations, when cells differ (e.g. slow bays, a long cross-aisle):
  // seconds for the move from `from` to `to`, used instead of move_duration_s.
  std::function<double(Position from, Position to)> duration_of;
};

class GridWorld final : public World, private EventHandler {
 public:
  GridWorld(EventQueue& queue, const GridWorldParams& params);

  void enter(VehicleId v, Position at) override;
  void start_move(VehicleId v, Direction d) override;
  void leave(VehicleId v) override;
  std::optional<VehiclePose> pose(VehicleId v) const override;

  std::size_t vehicle_count() const { return count_; }
  std::uint64_t moves_started() const { return moves_; }

 private:
  struct Vehicle {
    bool present = false;
    VehiclePose pose;
    std::uint64_t move_serial = 0;  // tells a pending arrival from a stale one
  };
  void on_event(std::uint64_t a, std::uint64_t b) override;
  Vehicle& must_find(VehicleId v, const char* what);

  EventQueue& queue_;
  GridWorldParams params_;
  Rng rng_;
  std::vector<Vehicle> vehicles_;  // indexed by VehicleId
  std::size_t count_ = 0;
  std::uint64_t moves_ = 0;
};

}  // namespace afada
