// `afada parking generate --bays N ... --out FILE`: parking lots as afada maps
// (and, with --sumo DIR, SUMO networks) from parking/lot_generator.hpp;
// `afada parking demand LOT ... --out FILE.csv`: arrivals (sim/demand.hpp);
// `afada parking native LOT ... --out DIR`: SUMO's own parking as the baseline
// (parking/sumo_native.hpp).
#pragma once

#include <CLI/CLI.hpp>

namespace afada {

void add_parking_command(CLI::App& app, int& exit_code);

}  // namespace afada
