// Why a robot took more steps than the optimum (the paper's §V score): its moves,
// judged from the world's trace alone (the moves and the failure process's start and
// end times), against BFS distances on the whole map and on the live map of the
// moment. Nothing the cells or the robot believe is consulted.
//
// A move from a to b costs 1 + F(b) - F(a) steps over the optimum, F being the whole
// map's distance to the current destination: over a trip these telescope to steps -
// optimum. On a grid without one-way cells a move costs 0 towards the destination
// and 2 away from it. Each move that costs is put in one category by what the live
// map said when it started:
//  - disconnected: the destination was unreachable on the live map;
//  - detour: a failed cell lay on every shortest way and the move was on a live
//    shortest way, not retracing the robot's own way (the failure's own cost);
//  - approach: the same, but retracing its way back from cells it had stepped onto
//    towards a failed cell that had already failed when it stepped there (the steps
//    the paper's "moves approaching failed cells" lose);
//  - new failure: the same retracing, but the cell failed after it had stepped
//    towards it (nobody could have known);
//  - stale: the move was on no live shortest way, and a cell on one of them had been
//    failed earlier in the run and was correct again (a detour for a recovered cell);
//  - other: on no live shortest way, and no failure explains it (the protocol's
//    random choice, a routing loop).
// So detour + approach + new_failure + stale + disconnected + other = steps -
// optimum for a robot that reached every destination (for one that did not: steps
// minus the whole-map distance it made good; docs/paper-evaluation.md).
// Waiting costs no step; its time is reported apart.
#pragma once

#include <cstdint>
#include <vector>

#include "core/grid_map.hpp"
#include "sim/traffic_run.hpp"
#include "worlds/failure_process.hpp"

namespace afada {

struct StepAttribution {
  std::uint64_t optimal_steps = 0;  // the whole task on the failure-free map
  std::uint64_t steps = 0;          // moves made
  std::uint64_t detour = 0;         // steps lost, by category (above), each a multiple of 2
  std::uint64_t approach = 0;
  std::uint64_t new_failure = 0;
  std::uint64_t stale = 0;
  std::uint64_t disconnected = 0;
  std::uint64_t other = 0;
  double wait_s = 0.0;               // standing still on a cell with a destination left
  double wait_disconnected_s = 0.0;  // of which, while the destination was unreachable
  std::uint64_t lost() const { return detour + approach + new_failure + stale + disconnected + other; }
};

// One vehicle's trace: `moves` its entries and moves as TrafficRun records them
// (scenario time, in the order they ended), `destinations` in the order it visits
// them, `failures` the failure process's history in scenario time, `end_s` when the
// run stopped (or the vehicle finished: waiting ends there). Moves not between
// adjacent cells: std::invalid_argument.
StepAttribution attribute_steps(const GridMap& map, Position start, const std::vector<Position>& destinations,
                                const std::vector<MoveRecord>& moves, const std::vector<FailureEvent>& failures,
                                double end_s);

}  // namespace afada
