// A lot's demand as a command gives it (`parking demand`, `native` and `compare`):
// the lot, a Poisson process or a SUMO route file, the dwell and the entry and exit
// choices as written, made into the arrivals that every run of the lot takes
// (parking/demand.hpp), with a line that says how they were made.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "sim/demand.hpp"

namespace afada::parking {

struct DemandRequest {
  std::string lot_file;  // an afada map with bays, entries and exits
  double rate_per_h = 0.0;
  bool rate_given = false;  // --rate: required unless routes_file is given
  double hours = 1.0;       // the Poisson arrivals' window
  std::string dwell = dwell_text(DwellSpec{});
  std::uint64_t seed = 1;
  std::string routes_file;  // a SUMO route file instead of the Poisson process
  std::string entry_choice = "uniform";
  std::string exit_choice = "uniform";
};

struct LotDemand {
  std::vector<Arrival> arrivals;
  LotPorts ports;
  std::string description;  // how it was made, all parameters
  double end_s = 0.0;       // the demand window [0, end_s)
};

// The arrivals at `map`, the lot of `r`. InputError naming the option
// ("command line: --dwell ...") for a value that makes no demand.
LotDemand make_lot_demand(const DemandRequest& r, const GridMap& map);

}  // namespace afada::parking
