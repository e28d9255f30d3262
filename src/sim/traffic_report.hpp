// What `afada run` writes: metrics.json (README, "afada run") and moves.csv, and a
// few lines for the terminal.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "sim/traffic_run.hpp"

namespace afada {

struct TrafficReportInfo {
  std::string scenario_file;
  double wall_seconds = 0.0;          // kept apart under "wall_clock"
  nlohmann::ordered_json backend;     // what the world backend reports of itself (SUMO: its oracle, errors)
  nlohmann::ordered_json wall_extra;  // backend wall-clock figures, kept under "wall_clock" too
};

nlohmann::ordered_json traffic_metrics(const TrafficRun& run, const TrafficReportInfo& info);

// Header vehicle,t_depart_s,t_arrive_s,from_x,from_y,to_x,to_y; one row per move,
// entry (empty from) and leave (empty to), in the order they ended; then the moves
// still under way at the end, with an empty t_arrive_s, by departure time.
std::string moves_csv(const TrafficRun& run);

std::string traffic_summary(const TrafficRun& run, const TrafficReportInfo& info);

}  // namespace afada
