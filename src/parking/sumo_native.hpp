// The SUMO-native parking baseline: the same lot and the same arrivals
// (sim/demand.hpp) simulated by SUMO's own machinery only, with no afada
// control: a parkingArea per bay, trips from entry to exit that park for their
// dwell, SUMO's parking search (rerouters with parkingAreaReroute) for a vehicle
// whose bay is taken, SUMO's own right of way at junctions. It runs the `sumo`
// program in a child process (never libsumo: the Debian 1.15 build has aborted in
// parking runs) and reads SUMO's outputs into metrics.json. docs/parking-native.md
// describes every choice, the metrics and the measured numbers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/grid_map.hpp"
#include "sim/demand.hpp"
#include "stats/summary.hpp"

namespace afada::parking {

// A vehicle's first target bay; SUMO's parking search takes over when it is full.
enum class InitialTarget : std::uint8_t {
  Random,   // uniformly among the bays, one stream per run seed
  Nearest,  // the bay nearest to the vehicle's entry (fewest moves; ties in reading order)
};
InitialTarget parse_initial_target(const std::string& text, const std::string& source);
std::string to_string(InitialTarget t);  // "random", "nearest"

struct NativeParams {
  // Junction type of every cell's junction. "priority" (default): SUMO's own right
  // of way; "unregulated" is the afada network as exported (nobody yields: SUMO then
  // registers merge collisions); also "right_before_left", "allway_stop".
  std::string junction_type = "priority";
  InitialTarget target = InitialTarget::Random;
  int alternatives = 25;  // parkingAreaReroute entries per rerouter: the nearest bays by route (1 .. bays)
  bool visible = true;    // rerouters know the occupancy of their alternatives (a guidance system)
  // false (default): a bay is entered and left only by the edge pair to its parking
  // cell, as a car parks; true: every move of the afada network, so SUMO's router
  // also drives through bays as short cuts across the one-way aisles.
  bool through_bays = false;
  double step_s = 1.0;                // SUMO's --step-length (its default)
  double time_to_teleport_s = 300.0;  // SUMO's default; < 0: never (a gridlock then lasts to the end)
  double drain_s = 3600.0;            // simulated after the last arrival's planned departure from its bay
  double until_s = 0.0;               // > 0: the simulation stops here at the latest (a fixed horizon)
  double cell_size_m = 8.0;           // the network's cells: every lane and every bay is this long
  // > 0: SUMO also writes fcd.xml, every so many simulated seconds (as `afada run
  // --fcd-every` does: the scale benchmark gives both runs the same outputs).
  double fcd_period_s = 0.0;
  // The vehicle type "car": afada's length, SUMO's default gap, afada's speed, no
  // driver imperfection (sigma 0, speedDev 0).
  double length_m = 3.2;
  double min_gap_m = 2.5;
  double max_speed_mps = 8.0;
  double accel = 2.6;
  double decel = 4.5;
  std::uint64_t seed = 1;  // the run's master seed: random targets and SUMO's --seed
};

// Throws InputError("command line: --alternatives ...") for values SUMO cannot use.
void check_native_params(const NativeParams& p);

// A bay as SUMO sees it: a parkingArea of capacity 1 on the lane of the edge from
// `from` (an aisle cell; the first neighbour in reading order that can enter the
// bay) into the bay's cell.
struct NativeBay {
  Position cell;
  Position from;
};

// SUMO's parking search on the edges into one cell: a rerouter whose alternatives
// are the bays nearest to that cell by route (fewest moves, ties in reading order),
// at most NativeParams::alternatives.
struct NativeSearch {
  Position cell;
  std::vector<Position> from;  // the cells whose edges into `cell` carry the rerouter
  std::vector<int> bays;       // indices into NativeLot::bays, nearest first
};

struct NativeLot {
  LotPorts ports;
  std::vector<NativeBay> bays;  // reading order; parkingArea "pa_c<x>_<y>"
  std::vector<NativeSearch> search;
  std::vector<int> nearest_to_entry;    // per entry: index of its nearest bay
  std::set<std::string> dropped_edges;  // edges of the afada network the lot leaves out (through bays)
};

// Throws InputError naming `source` if the lot has no entry, exit or bay, or a bay
// that some entry cannot reach or that cannot reach some exit (by the moves SUMO
// gets: see NativeParams::through_bays).
NativeLot native_lot(const GridMap& map, const std::string& source, const NativeParams& p);

std::string parking_area_id(Position bay);  // "pa_c<x>_<y>"

// SUMO's input files, as written into the run folder.
std::string native_additional_xml(const NativeLot& lot, const NativeParams& p, double end_s);
std::string native_routes_xml(const NativeLot& lot, const std::vector<Arrival>& arrivals, const NativeParams& p);
std::string native_config_xml(const std::string& net_file, const NativeParams& p, double end_s);

// The simulated end: the last arrival's planned departure from its bay plus drain_s.
double native_end_s(const std::vector<Arrival>& arrivals, const NativeParams& p);

// One parking stay from SUMO's stop-output; end_s < 0 while still parked at the end.
struct Stay {
  std::string vehicle;
  std::string parking_area;
  double start_s = 0.0;
  double end_s = -1.0;
};
std::vector<Stay> read_stays(const std::string& stop_output_xml, const std::string& source);
// Pairs of stays in one parking area that overlap in time (each should be empty:
// a bay holds one vehicle). Independent of SUMO's own bookkeeping.
std::vector<std::pair<Stay, Stay>> overlapping_stays(std::vector<Stay> stays);

struct NativeMetrics {
  int arrivals = 0;                 // vehicles in the demand
  int inserted = 0;                 // entered the lot (SUMO inserted them)
  int served = 0;                   // entered, parked, left by an exit
  int arrived_without_parking = 0;  // left without a stay (a teleport skipped the stop)
  int inside_at_end = 0;            // in the lot at the end (driving, searching or parked)
  int parked_at_end = 0;
  int queued_at_end = 0;          // not yet inserted at the end (SUMO's insertion backlog)
  bool accounts = false;          // arrivals == served + arrived_without_parking + inside_at_end + queued_at_end
  double throughput_per_h = 0.0;  // services completed in [0, demand end) per hour of it
  double throughput_per_h_second_half = 0.0;  // the same over [demand end / 2, demand end): the lot filled
  stats::Summary search_s;        // insertion to the start of the parking stop
  stats::Summary exit_s;          // end of the parking stop to leaving by the exit
  stats::Summary depart_delay_s;  // tripinfo departDelay: waiting at the entry to be inserted
  stats::Summary reroutes;        // parking-search reroutes per inserted vehicle (rerouteNo - 1)
  int max_waiting_to_enter = 0;               // summary-output `waiting`, maximum over time
  double mean_waiting_to_enter = 0.0;
  int max_parked = 0;                    // occupied bays, maximum over time
  double mean_parked = 0.0;              // time-average over [0, demand end)
  double mean_parked_second_half = 0.0;  // over [demand end / 2, demand end): the lot filled
  int bays = 0;
  int bay_overlaps = 0;  // overlapping_stays of the stop-output
  int teleports = 0, teleports_jam = 0, teleports_yield = 0, teleports_wrong_lane = 0;
  int collisions = 0;  // SUMO's own count (lane collisions; --collision.action warn)
  int sumo_warnings = 0;
  int sumo_exit_status = 0;   // of the `sumo` process (non-zero: a crash; outputs partial)
  std::string problem;        // non-empty: sumo crashed or its outputs could not be read
  double end_s = 0.0;         // simulated end
  double demand_end_s = 0.0;  // the last arrival (or the demand's duration)
  double wall_s = 0.0;        // sumo's run, wall clock
};

struct NativeRun {
  std::filesystem::path dir;
  std::string lot_name;  // the map's stem: <lot>.net.xml
  std::string demand;    // how the arrivals were made, for metrics.json
  double demand_end_s = 0.0;
};

// Writes the network (<lot>.nod/.edg/.net.xml with p.junction_type), native.add.xml,
// native.rou.xml, native.sumocfg and arrivals.csv into run.dir (created if
// missing), runs `sumo -c native.sumocfg` there, and writes sumo.log,
// metrics.json and timeline.csv (per minute: parked, waiting to enter, in the lot)
// beside SUMO's outputs. Validates everything before it writes anything.
NativeMetrics run_native(const GridMap& map, const std::string& lot_source, const std::vector<Arrival>& arrivals,
                         const NativeParams& p, const NativeRun& run);

// The metrics from a run folder's SUMO outputs (tripinfo.xml, stops.xml,
// summary.xml, statistics.xml, sumo.log).
NativeMetrics read_native_outputs(const std::filesystem::path& dir, const std::vector<Arrival>& arrivals, int bays,
                                  double demand_end_s);

}  // namespace afada::parking
