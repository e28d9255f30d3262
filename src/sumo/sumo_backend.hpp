// Running a traffic scenario on SUMO: the network of the scenario's map is written
// into the run's folder, the reservation timing learns the longest SUMO move, and
// TrafficRun gets a SumoWorld in place of the grid. The run owns its world: what
// the app needs of SUMO while and after it runs (the oracles, frames, the replay)
// it reaches through the run (sumo_world).
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cells/cell_network.hpp"
#include "sim/traffic_run.hpp"
#include "sumo/sumo_pictures.hpp"
#include "sumo/sumo_world.hpp"

namespace afada::sumo {

// InputError unless the scenario's map (with the cells its events add) makes a
// SUMO network: sumo::check_network_cells, for before any work.
void check_sumo_network(const Scenario& scenario);

// Writes DIR/network.{nod,edg,net}.xml for the scenario's map and cell size, sets
// the scenario's backend to SUMO and its protocol timing to SUMO's longest move,
// and returns the factory for TrafficRun: a SumoWorld of `params` (the caller's
// choices: client, threads, pacing, fcd period), the rest filled from the scenario.
// With `outputs`, SUMO writes fcd.xml, tripinfo.xml, summary.xml, statistics.xml
// and collisions.xml into DIR as well.
TrafficRun::WorldFactory prepare_sumo(Scenario& scenario, const std::filesystem::path& dir, bool outputs,
                                      SumoWorldParams params = {});

// The SUMO world a run moves its vehicles in, for as long as the run lives; null
// for a run on the grid.
SumoWorld* sumo_world(TrafficRun& run);
const SumoWorld* sumo_world(const TrafficRun& run);

// A cell's state in the pictures, the first that holds: absent, failed (crashed),
// occupied (a vehicle's body on it, by the floor sensor), reserved (promised to a
// vehicle), a vacant bay, free.
CellState cell_state(const CellNetwork& network, Position p);
// Draws the network's cells in sumo-gui, coloured by cell_state after every step
// (see cell_colour).
void show_cells(SumoWorld& world, const CellNetwork& network);

// What metrics.json says of the SUMO world (the vehicle type, both oracles, SUMO's
// errors; times in scenario time, after `warmup_s`), and one line for the terminal.
// Its wall-clock figures are SumoWorld::wall_table.
nlohmann::ordered_json backend_report(const SumoWorld& world, double warmup_s);
std::string backend_summary(const SumoWorld& world);

}  // namespace afada::sumo
