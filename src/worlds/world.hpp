// The physical world the protocol moves vehicles in: start a
// move from a cell to a neighbour, be told of the arrival, ask where a vehicle
// physically is. GridWorld implements it here, SumoWorld on SUMO
// (src/sumo/sumo_world.hpp); protocol code talks to this interface only.
//
// A world is physics, not policy: it carries out any move it is told to, even an
// illegal one, so that the monitors (which watch the same events) can catch it.
#pragma once

#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/event_queue.hpp"
#include "core/ids.hpp"

namespace afada {

// Where a vehicle physically is: on a cell, or between two while moving.
struct VehiclePose {
  Position at;                 // the cell it stands on, or is leaving
  std::optional<Position> to;  // the cell it is entering, while moving
  bool moving() const { return to.has_value(); }
};

// Hears what happens in a world, in the order it happens.
class WorldObserver {
 public:
  virtual void on_enter(VehicleId /*v*/, Position /*at*/) {}
  virtual void on_depart(VehicleId /*v*/, Position /*from*/, Position /*to*/) {}
  virtual void on_arrive(VehicleId /*v*/, Position /*from*/, Position /*at*/) {}
  virtual void on_leave(VehicleId /*v*/, Position /*at*/) {}

 protected:
  WorldObserver() = default;
  ~WorldObserver() = default;
  // Observers are registered by address: not copyable or movable.
  WorldObserver(const WorldObserver&) = delete;
  WorldObserver& operator=(const WorldObserver&) = delete;
};

class World {
 public:
  virtual ~World() = default;

  // A vehicle enters the system standing on `at`. Throws std::logic_error if the id
  // is already in the world.
  virtual void enter(VehicleId v, Position at) = 0;
  // Starts a move to the neighbour in direction `d`; observers hear on_depart now
  // and on_arrive when it is there. Throws std::logic_error if the vehicle is not
  // in the world or already moving.
  virtual void start_move(VehicleId v, Direction d) = 0;
  // Starts a move to the neighbour in direction `d` that will not end there: the
  // vehicle promises to start the moves `then`, in order, each the moment it
  // arrives (start_move from on_arrive), and to rest only after the last. A world
  // whose vehicles have momentum (SUMO) drives through the cells in between
  // without braking; observers hear every arrival and departure as usual. The
  // grid has no momentum: each move is one like any other.
  virtual void start_move_through(VehicleId v, Direction d, const std::vector<Direction>& then) {
    static_cast<void>(then);
    start_move(v, d);
  }
  // The vehicle leaves the system from the cell it stands on. Throws
  // std::logic_error if it is not in the world or still moving.
  virtual void leave(VehicleId v) = 0;
  virtual std::optional<VehiclePose> pose(VehicleId v) const = 0;

  // Advances the run to `until`: the event queue and the world together. A world
  // that only schedules events (the grid) just runs the queue; one with a clock of
  // its own (SUMO) steps it and runs the queue up to its time before each step.
  virtual void run_until(EventQueue& queue, SimTime until) { queue.run_until(until); }
  // The scenario's time starts now (the cells' warm-up is over, vehicles come next).
  virtual void begin_scenario() {}

  // Observers are called in the order they were added, and every observer hears an
  // event before any hears the next: an observer that acts (enters, moves, leaves)
  // from inside a callback has its events queued and delivered after the current
  // one. An observer must stay registered while the world notifies.
  void add_observer(WorldObserver& o) { observers_.push_back(&o); }
  void remove_observer(WorldObserver& o);

 protected:
  void notify_enter(VehicleId v, Position at) { notify({Event::Enter, v, at, at}); }
  void notify_depart(VehicleId v, Position from, Position to) { notify({Event::Depart, v, from, to}); }
  void notify_arrive(VehicleId v, Position from, Position at) { notify({Event::Arrive, v, from, at}); }
  void notify_leave(VehicleId v, Position at) { notify({Event::Leave, v, at, at}); }

 private:
  struct Event {
    enum Kind { Enter, Depart, Arrive, Leave } kind;
    VehicleId vehicle;
    Position a;
    Position b;
  };
  void notify(const Event& e);

  std::vector<WorldObserver*> observers_;
  std::vector<Event> queued_;
  bool notifying_ = false;
};

}  // namespace afada
