// What a routing run writes: the JSON report (docs in README, "afada routing") and
// the final tables as CSV.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "sim/routing_run.hpp"

namespace afada {

struct RoutingReportInfo {
  std::string map_file;
  bool max_diameter_defaulted = false;
  double wall_seconds = 0.0;  // kept apart under "wall_clock"
};

// Shared by the reports: a channel's counts of one message kind, and a recovery
// mode's name ("keep", "empty", "corrupt").
nlohmann::ordered_json counts_json(const MessageCounts& c);
std::string recovery_name(RecoveryState r);

nlohmann::ordered_json routing_report(const RoutingRun& run, const RoutingReportInfo& info);

// Header cell_x,cell_y,dest_x,dest_y,dist,next_x,next_y; one row per entry of every
// live cell, cells and destinations in id order (row-major). next is the cell
// itself for its own entry.
std::string routing_tables_csv(const CellNetwork& network);

// A few lines for a person: the map, the parameters, and each event's outcome.
std::string routing_summary(const RoutingRun& run, const RoutingReportInfo& info);

}  // namespace afada
