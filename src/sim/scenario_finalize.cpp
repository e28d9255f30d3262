// finalize_scenario (sim/scenario.hpp): what follows from a scenario's fields, and
// the checks of its timing and its vehicles, after it is read or changed.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "core/input_error.hpp"
#include "sim/scenario.hpp"

namespace afada {

namespace {

// Cells may fail or be taken away during the run.
bool floor_may_fail(const Scenario& s) {
  return s.dynamics.has_value() || std::any_of(s.events.begin(), s.events.end(), [](const ScriptedEvent& e) {
           return e.kind == ScriptedEvent::Kind::Crash || e.kind == ScriptedEvent::Kind::Remove;
         });
}

// Timeouts that the links' delays make hopeless would stop every vehicle (never
// unsafe, but never moving either): refuse them with what to change.
void check_timing(const Scenario& s) {
  const ReservationParams& r = s.network.reservation;
  const double cell_hop = s.network.channel.latency_s + s.network.channel.latency_jitter_s;
  const double vehicle_hop = s.network.vehicle_link.latency_s + s.network.vehicle_link.latency_jitter_s;
  auto fail = [&](const std::string& what) { throw InputError(s.source, 0, "protocol timing: " + what); };
  if (r.reply_timeout_s <= 2.0 * r.horizon * cell_hop) {
    fail(fmt::format("reply_timeout_s {} must exceed 2 x horizon {} x the cell link's latency + jitter {} s",
                     r.reply_timeout_s, r.horizon, cell_hop));
  }
  if (s.vehicle.ask_timeout_s <= r.reply_timeout_s + 2.0 * vehicle_hop) {
    fail(fmt::format("ask_timeout_s {} must exceed reply_timeout_s {} + 2 x the vehicle link's latency + jitter {} s",
                     s.vehicle.ask_timeout_s, r.reply_timeout_s, vehicle_hop));
  }
  if (r.drive_through && s.drive_through_line != 0 && floor_may_fail(s)) {
    throw InputError(s.source, s.drive_through_line,
                     "drive_through: a vehicle that drives through commits to cells it cannot see yet, so not where "
                     "cells fail or are removed (dynamics, crash or remove events); say drive_through: false");
  }
  if (r.timing.use_window_s < s.vehicle.ask_timeout_s) {
    fail(fmt::format("use_window_s {} must be at least ask_timeout_s {} (else grants in time are dropped)",
                     r.timing.use_window_s, s.vehicle.ask_timeout_s));
  }
}

}  // namespace

namespace {

// The grid's longest move: its slowest cell's move time, plus jitter.
double grid_move_time_bound_s(const Scenario& s) {
  double slowest = s.world.move_duration_s;
  for (const auto& [p, t] : s.cell_move_time_s) slowest = std::max(slowest, t);
  return slowest + s.world.move_jitter_s;
}

// The vehicles and the cells agree on one timing; the longest move is the world's.
void derive_protocol_timing(Scenario& s) {
  s.network.reservation.timing.move_time_max_s = s.world_move_time_bound_s.value_or(grid_move_time_bound_s(s));
  s.vehicle.timing = s.network.reservation.timing;
}

// One seed for every stream, and the one timing the vehicles and the cells share.
void share_seed_and_timing(Scenario& s) {
  s.network.seed = s.seed;
  s.world.seed = s.seed;
  if (s.dynamics) s.dynamics->seed = s.seed;
  if (!s.cell_move_time_s.empty()) {
    const double base = s.world.move_duration_s;
    s.world.duration_of = [times = s.cell_move_time_s, base](Position from, Position to) {
      auto time_of = [&](Position p) {
        const auto it = times.find(p);
        return it == times.end() ? base : it->second;
      };
      return 0.5 * (time_of(from) + time_of(to));
    };
  }
  derive_protocol_timing(s);
  // Multi-step drives through by default, but not onto cells that may fail
  // before the vehicle gets there (it could not stop for them).
  if (s.drive_through_line == 0 && floor_may_fail(s)) s.network.reservation.drive_through = false;
  s.vehicle.ranked = s.network.reservation.tie_break == ReservationParams::TieBreak::Inherit;
  s.vehicle.drive_through = s.network.reservation.drive_through;
}

// What a vehicle asks of the controller, and a lifelong one of the rest of its spec.
void check_vehicle_kind(const Scenario& s, const VehicleSpec& v) {
  if (v.park != BaySearch::None && s.controller != Controller::Afada) {
    throw InputError(s.source, v.line,
                     fmt::format("vehicle {}: park needs controller afada (the cells find bays)", v.name));
  }
  if (!v.lifelong) return;
  // It never ends its trip (it neither leaves nor stays), and the run, not a
  // lot's demand, gives it its goals for the cells to guide it to.
  const char* clash = nullptr;
  if (v.leave_at_end) {
    clash = "leave: true (it never ends its trip)";
  } else if (v.any_one) {
    clash = "order: one (it never ends its trip)";
  } else if (v.park != BaySearch::None) {
    clash = "park (a lot's car looks for a bay, not for goals)";
  } else if (s.controller != Controller::Afada) {
    clash = "controller self_nav (the cells guide lifelong vehicles)";
  }
  if (clash) throw InputError(s.source, v.line, fmt::format("vehicle {}: lifelong does not go with {}", v.name, clash));
}

// Where a vehicle starts and goes: cells of the map (or added by an event), and no
// two vehicles starting on one cell, or ending and staying on one.
class VehiclePlaces {
 public:
  explicit VehiclePlaces(const Scenario& s) : s_(s) {
    for (const ScriptedEvent& e : s.events) {
      if (e.kind == ScriptedEvent::Kind::Add) added_.insert(e.cell);
    }
  }

  void check(const VehicleSpec& v) {
    if (!v.leave_at_end && !v.lifelong && !v.destinations.empty()) {
      // Where it may end and stay: its last destination, or any, in any order.
      std::set<Position> finals{v.destinations.back()};
      if (v.any_order || v.any_one) finals.insert(v.destinations.begin(), v.destinations.end());
      for (Position f : finals) {
        const auto [it, fresh] = resting_.emplace(f, v.name);
        if (!fresh) {
          throw InputError(s_.source, v.line,
                           fmt::format("vehicles {} and {} may both end, and stay, on {}: one of them could never "
                                       "finish",
                                       it->second, v.name, to_string(f)));
        }
      }
    }
    if (!s_.map.has_cell(v.start)) {
      throw InputError(s_.source, v.line,
                       fmt::format("vehicle {}: start {} is not a cell of the map", v.name, to_string(v.start)));
    }
    for (const Position& d : v.destinations) {
      if (!s_.map.has_cell(d) && added_.count(d) == 0) {
        throw InputError(s_.source, v.line,
                         fmt::format("vehicle {}: destination {} is not a cell of the map, nor added by an event",
                                     v.name, to_string(d)));
      }
    }
    if (!v.from_outside && v.enter_s == 0.0) {
      const auto [it, fresh] = placed_.emplace(v.start, v.name);
      if (!fresh) {
        throw InputError(s_.source, v.line,
                         fmt::format("vehicles {} and {} both start on {}", it->second, v.name, to_string(v.start)));
      }
    }
  }

 private:
  const Scenario& s_;
  std::set<Position> added_;  // a cell that is there at the start, or is added by an event
  std::map<Position, std::string> placed_;
  std::map<Position, std::string> resting_;  // where vehicles that stay end up
};

}  // namespace

void set_world_move_time_bound(Scenario& s, double bound_s) {
  s.world_move_time_bound_s = bound_s;
  derive_protocol_timing(s);
}

void finalize_scenario(Scenario& s) {
  check_timing(s);
  share_seed_and_timing(s);
  VehiclePlaces places(s);
  std::set<std::string> names;
  for (const VehicleSpec& v : s.vehicles) {
    if (!names.insert(v.name).second) {
      throw InputError(s.source, v.line, fmt::format("two vehicles are named '{}'", v.name));
    }
    check_vehicle_kind(s, v);
    places.check(v);
  }
}

}  // namespace afada
