// Running a traffic scenario on SUMO: the network of the scenario's map is written
// into the run's folder, the reservation timing learns the longest SUMO move, and
// TrafficRun gets a SumoWorld in place of the grid.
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

struct SumoBackend {
  SumoWorldParams params;
  SumoWorld* world = nullptr;  // set when the run creates it; owned by the run
};

// InputError unless the scenario's map (with the cells its events add) makes a
// SUMO network: sumo::check_network_cells, for before any work.
void check_sumo_network(const Scenario& scenario);

// Writes DIR/network.{nod,edg,net}.xml for the scenario's map and cell size, sets
// the scenario's protocol timing to SUMO's longest move, and returns the factory
// for TrafficRun. With `outputs`, SUMO writes fcd.xml, tripinfo.xml, summary.xml,
// statistics.xml and collisions.xml into DIR as well.
TrafficRun::WorldFactory prepare_sumo(Scenario& scenario, const std::filesystem::path& dir, bool outputs,
                                      const std::shared_ptr<SumoBackend>& backend);

// A cell's state in the pictures, the first that holds: absent, failed (crashed),
// occupied (a vehicle's body on it, by the floor sensor), reserved (promised to a
// vehicle), a vacant bay, free.
CellState cell_state(const CellNetwork& network, Position p);
// Draws the network's cells in sumo-gui, coloured by cell_state after every step
// (see cell_colour). The world must be open.
void show_cells(const SumoBackend& backend, const CellNetwork& network);

// What metrics.json says of the SUMO world (the vehicle type, both oracles, SUMO's
// errors; times in scenario time, after `warmup_s`), its wall-clock figures (kept
// under "wall_clock"), and one line for the terminal. The world must be open.
nlohmann::ordered_json backend_report(const SumoBackend& backend, double warmup_s);
nlohmann::ordered_json backend_wall_report(const SumoBackend& backend, double wall_s);
std::string backend_summary(const SumoBackend& backend);

}  // namespace afada::sumo
