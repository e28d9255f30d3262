// What a SumoWorld (sumo/sumo_world.hpp) is made of: its parameters, SUMO's command
// line for them, the longest move they allow (what the reservation timing must
// assume), and the SUMO ids of afada's vehicles.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/ids.hpp"
#include "sumo/sumo_session.hpp"

namespace afada::sumo {

struct SumoWorldParams {
  std::filesystem::path net_file;  // built by write_network for the same cells and cell size
  std::set<Position> added_cells;  // cells scripted events add (in the network from the start)
  double cell_size_m = 8.0;
  double step_s = 0.1;
  // The vehicle type, "afada": shorter than half a cell, so that at rest (front at
  // the junction) its body lies wholly in that cell; no speed deviation.
  double length_m = 3.2;
  double max_speed_mps = 8.0;
  double accel = 2.6;  // SUMO's defaults for a passenger car
  double decel = 4.5;
  // The run's master seed: SUMO's --seed is derived from it (sumo_seed).
  std::uint64_t seed = 1;
  // Where SUMO writes fcd, tripinfo, summary, statistics and collisions; none: no files.
  std::optional<std::filesystem::path> output_dir;
  double fcd_period_s = 0.0;  // > 0: fcd.xml and summary.xml every so many seconds, not every step (big runs)
  // libsumo in process by default; libtraci with `sumo` or `sumo-gui` (pictures).
  SessionOptions session;
  // > 0: from the scenario's start, SUMO's time runs at most this many times as
  // fast as the wall clock (1: real time, to watch in sumo-gui); 0: flat out.
  double realtime = 0.0;
  // The cells' events of each step run on a second thread while SUMO steps (the
  // results are the same either way; docs/sumo-backend.md, "Two cores").
  bool two_threads = true;
};

// The id of afada's one vehicle type in SUMO.
inline constexpr const char* kVehicleType = "afada";

// SUMO's options for a world of these parameters (without the program name).
std::vector<std::string> sumo_options(const SumoWorldParams& p);
// SUMO's --seed: a stream of its own of the master seed, in SUMO's range (an int).
int sumo_seed(std::uint64_t master);

// The longest a move from one cell centre to the next can take with these
// parameters: the rest-to-rest profile, plus a quarter and two steps for SUMO's
// discrete stopping (what the reservation timing must assume).
double move_time_bound_s(const SumoWorldParams& p);

// Whether our oracle's reads of a moving vehicle come less than an edge's length
// (one cell) of driving apart. It reads the vehicle again at the first step at
// which it could have reached the next place where its cover changes, at most a
// cell less its length ahead; so between reads it drives less than that plus one
// step at top speed. If a step at top speed is shorter than the vehicle, that is
// less than an edge: a vehicle found no further back on its lane than at its last
// read is still on the same edge (on the next one it would be further back), and
// SUMO need not be asked which edge that is.
bool reads_less_than_an_edge_apart(const SumoWorldParams& p);

std::string sumo_id(VehicleId v);                                 // "v3"
std::optional<VehicleId> vehicle_of(const std::string& sumo_id);  // "v3" -> 3; none for others

}  // namespace afada::sumo
