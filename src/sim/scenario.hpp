// A traffic scenario: the map, the protocol and its parameters, channel faults,
// the dynamic environment, scripted topology changes and the vehicles. Read from
// the YAML format of docs/scenario-format.md; every field has a documented default,
// and what the run used is written back into metrics.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cells/cell_network.hpp"
#include "core/grid_map.hpp"
#include "core/memory_size.hpp"
#include "sim/demand.hpp"
#include "sim/scripted_event.hpp"
#include "vehicles/guided_vehicle.hpp"
#include "worlds/failure_process.hpp"
#include "worlds/grid_world.hpp"

namespace afada {

struct VehicleSpec {
  std::string name;  // "v<index>" unless given
  Position start;    // where it stands at enter_s, or the entry it waits at
  std::vector<Position> destinations;
  bool any_order = false;
  double enter_s = 0.0;
  bool from_outside = false;         // waits outside `start` until the cell lets it in (always when enter_s > 0)
  bool leave_at_end = false;         // leaves the system at its last destination
  double dwell_s = 0.0;              // stays this long at each destination but the last
  int line = 0;                      // where the scenario file gave it
  bool any_one = false;              // order `one`: reaching any one destination ends the trip (a lot's exits)
  BaySearch park = BaySearch::None;  // parks in a vacant bay it finds with the cells, before its destinations
  // Lifelong (the League of Robot Runners' setting): at its last destination it is
  // given a new one, a random cell of the map it can reach and come back from, and
  // so on until the run's duration_s; it is never done.
  bool lifelong = false;
};

enum class Controller { Afada, SelfNav };
std::string_view controller_name(Controller c);  // "afada", "self_nav"

// The world a run moves its vehicles in: the built-in grid, or SUMO (libsumo or
// libtraci; sumo/sumo_backend.hpp).
enum class Backend { Grid, Sumo };
std::string_view backend_name(Backend b);  // "grid", "sumo": as scenarios, options and outputs spell it
// The backend `name` spells; InputError(source, line) saying what is expected otherwise.
Backend parse_backend(std::string_view name, const std::string& source, int line = 0);

// Whether `seconds` is a whole number of milliseconds (SUMO's clock resolution).
bool whole_milliseconds(double seconds);

struct Scenario {
  std::string source;  // the file it came from (for messages)
  std::string name;
  std::filesystem::path map_file;
  GridMap map;
  double cell_size_m = 8.0;  // as `afada net` (a car-sized cell)
  double sumo_step_s = 0.1;  // SUMO's step length on the SUMO backend
  std::uint64_t seed = 1;
  Backend backend = Backend::Grid;
  bool backend_given = false;  // the file named one (else `afada run` picks SUMO)
  Controller controller = Controller::Afada;
  double duration_s = 3600.0;  // time limit after warm-up
  // Before the vehicles start: routing runs until every table is correct (none),
  // or for this many seconds.
  std::optional<double> warmup_s;
  CellNetworkParams network;
  GridWorldParams world;
  // The longest move of a world with a physics of its own (SUMO's, reported by the
  // SUMO backend through set_world_move_time_bound); none: the grid's, its slowest
  // move time plus jitter. The protocol timing assumes it (finalize_scenario).
  std::optional<double> world_move_time_bound_s;
  // Cells slower (or faster) than world.move_duration_s: a move takes the mean of
  // its two cells' times (half a cell on each side).
  std::map<Position, double> cell_move_time_s;
  GuidedVehicleParams vehicle;
  // The line that set protocol.drive_through (0: multi-step's default, which is
  // off where cells fail: finalize_scenario).
  int drive_through_line = 0;
  std::optional<FailureParams> dynamics;  // the paper's p/q process, if any
  std::vector<Position> may_fail;         // cells the process draws for (map order)
  std::vector<ScriptedEvent> events;      // times after warm-up
  std::vector<VehicleSpec> vehicles;
  std::string scen_file;  // the movingai .scen the vehicles came from, if any
  // A parking lot's demand (`parking:`): its vehicles are drawn from it (or read
  // from a SUMO route file), each arriving at an entry, parking in a bay it finds
  // with the cells (`search`), and leaving by its exit.
  struct Parking {
    BaySearch search = BaySearch::Gradient;
    parking::DemandDef demand;
    std::filesystem::path routes;  // a SUMO route file instead of the Poisson process
    bool any_exit = false;         // exit_choice `any`: the exit nearest to its bay, as the cells find it
  };
  std::optional<Parking> parking;
  // `routing: {destinations: used}`: the tables route only to the cells the
  // vehicles ask routes to (scenario_destinations), in network.destinations.
  bool route_used_destinations = false;
};

// A lot's vehicles from its demand's arrivals: each waits outside its entry from its
// arrival time, looks for a bay with the cells (p.search), dwells, and leaves by its
// exit (any exit, the one the cells find nearest its bay, with p.any_exit). `line`:
// where a scenario file gave the demand (0: none).
std::vector<VehicleSpec> parking_vehicles(const Scenario::Parking& p, const parking::LotPorts& ports,
                                          const std::vector<parking::Arrival>& arrivals, int line = 0);

// The cells a scenario's vehicles and cells ask routes to, by increasing id: every
// vehicle destination (a lot's exits included), and every bay of the map when a
// vehicle parks (a booked bay is driven to, and BayFreed is routed to its bay).
// The entries and the parking gradient need none: a vehicle waits outside its
// entry, and the distance to a vacant bay is a vector of its own.
std::vector<CellId> scenario_destinations(const Scenario& s);

// Reads and checks a scenario; paths inside it are relative to its own folder.
// Throws InputError (file, line, what was expected) on anything wrong, a map whose
// routing would take more memory than `limit` included (checked as soon as the map
// is read, before anything is computed from it).
Scenario read_scenario(const std::filesystem::path& file, const MemoryLimit& limit = {});
Scenario parse_scenario(const std::string& text, const std::string& source, const std::filesystem::path& base_dir,
                        const MemoryLimit& limit = {});

// Fills in what follows from other fields (D, the timing the vehicles and cells
// share, the horizon of a protocol name) and checks the vehicles against the map.
void finalize_scenario(Scenario& s);

// The world the scenario runs in reports its longest move: the protocol timing
// assumes it from now on, in place of the grid's.
void set_world_move_time_bound(Scenario& s, double bound_s);

}  // namespace afada
