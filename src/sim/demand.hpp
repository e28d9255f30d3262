// Demand for a parking lot: vehicles that arrive at the lot's entries,
// stay in a bay for a dwell time and leave by an exit. Drawn from a Poisson
// process of a given rate, or read from a SUMO route file (<vehicle>, <trip>,
// <flow> with SUMO 1.15's own flow semantics), as one list sorted by time that the
// afada run and the SUMO-native baseline (parking/sumo_native.hpp) both take.
// docs/parking-native.md describes the choices; one seed gives one list.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/grid_map.hpp"
#include "core/rng.hpp"

namespace afada::parking {

// ---- dwell times ---------------------------------------------------------------

enum class DwellKind : std::uint8_t { Fixed, Exponential, Uniform, Lognormal };

// A dwell-time distribution, written `fixed:600`, `exp:1800`, `uniform:600:3600`
// or `lognormal:1800:0.5` (parse_dwell). All times in seconds.
struct DwellSpec {
  DwellKind kind = DwellKind::Exponential;
  double mean_s = 1800.0;  // fixed: the value; exp and lognormal: the mean (> 0)
  double min_s = 0.0;      // uniform: lower bound (>= 0)
  double max_s = 0.0;      // uniform: upper bound (>= min_s)
  double sigma = 0.0;      // lognormal: standard deviation of ln(dwell) (> 0); mu = ln(mean) - sigma^2/2
};

// Throws InputError("<source>: ...") naming the field that is wrong and the forms
// that are accepted.
DwellSpec parse_dwell(const std::string& text, const std::string& source = "--dwell");
std::string dwell_text(const DwellSpec& spec);  // the canonical form, e.g. "exp:1800"
double dwell_mean_s(const DwellSpec& spec);
// One draw; the distributions are written out here (not <random>'s), so a seed
// gives the same times everywhere.
double draw_dwell_s(const DwellSpec& spec, Rng& rng);

// ---- the lot's entries and exits ----------------------------------------------

// Entry and exit cells in reading order (row by row from the top, left to right):
// for generated lots that is entry1, entry2, ... and exit1, ... (parking/README.md).
struct LotPorts {
  std::vector<Position> entries;
  std::vector<Position> exits;
};

// Throws InputError naming `source` if the map has no entry or no exit.
LotPorts lot_ports(const GridMap& map, const std::string& source);

// ---- arrivals -----------------------------------------------------------------

// Which entry a drawn vehicle uses: uniformly at random, or entry k mod E for the
// k-th vehicle (round-robin, in time order).
enum class EntryChoice : std::uint8_t { Uniform, RoundRobin };
// Which exit: uniformly at random, or the one nearest to the vehicle's entry
// (Manhattan distance on the grid; ties to the lower index).
enum class ExitChoice : std::uint8_t { Uniform, Nearest };

EntryChoice parse_entry_choice(const std::string& text, const std::string& source);
ExitChoice parse_exit_choice(const std::string& text, const std::string& source);
std::string to_string(EntryChoice c);  // "uniform", "round-robin"
std::string to_string(ExitChoice c);   // "uniform", "nearest"

struct Arrival {
  std::string id;      // "v0", "v1", ... in time order; from a route file its own id ("<flow>.<k>" for flows)
  double t_s = 0.0;    // when the vehicle reaches its entry, s (multiples of 1 ms, SUMO's resolution)
  int entry = 0;       // index into LotPorts::entries
  int exit = 0;        // index into LotPorts::exits
  double dwell_s = 0;  // how long it stays in its bay, s (multiples of 1 ms)
};

struct DemandDef {
  double rate_per_h = 100.0;   // Poisson arrivals per hour, over the whole lot (> 0)
  double duration_s = 3600.0;  // arrivals in [0, duration_s) (> 0)
  DwellSpec dwell;             // dwell of every drawn vehicle, and of route-file vehicles without a stop duration
  EntryChoice entry_choice = EntryChoice::Uniform;
  ExitChoice exit_choice = ExitChoice::Uniform;
  std::uint64_t seed = 1;  // the master seed: separate streams for times, entries, exits, dwells
};

// Throws InputError("command line: --rate ...") for a value that makes no demand.
void check_demand_def(const DemandDef& def);

// Poisson arrivals: exponential headways of mean 3600 / rate_per_h seconds from 0
// until duration_s. Sorted by time.
std::vector<Arrival> poisson_arrivals(const DemandDef& def, const LotPorts& ports);

// Arrivals from a SUMO route file's <vehicle>, <trip> and <flow> elements. Flows
// follow SUMO 1.15: `period` and `vehsPerHour` (or `perHour`) are fixed headways
// from `begin`, departures before `end` (default begin + 24 h) or `number` of them;
// `number` alone spreads them evenly, one every (end - begin) / number; `probability`
// is a Bernoulli trial every whole second from begin while before end (at most
// `number`); `period="exp(r)"` Poisson arrivals of rate r per second. The entry is
// the vehicle's `fromJunction`, the start of its `from` edge or of its route's first
// edge; the exit its `toJunction`, the end of its `to` edge or of its route's last
// edge; when it names none, one is chosen as for drawn vehicles. The dwell is its
// first <stop>'s `duration`, else drawn from def.dwell. Throws InputError naming
// the file, the line and the attribute for anything it cannot use.
std::vector<Arrival> route_file_arrivals(const std::string& xml, const std::string& source, const DemandDef& def,
                                         const LotPorts& ports);
std::vector<Arrival> read_route_file(const std::filesystem::path& file, const DemandDef& def, const LotPorts& ports);

// CSV, one row per arrival: id,t_s,entry,exit,dwell_s,entry_cell,exit_cell
// (entry/exit as indices from 0; the cells as SUMO junction ids "c<x>_<y>").
std::string arrivals_csv(const std::vector<Arrival>& arrivals, const LotPorts& ports);

}  // namespace afada::parking
