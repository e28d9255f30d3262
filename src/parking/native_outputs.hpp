// Reading a native SUMO run's outputs (tripinfo, summary, statistics, stop output,
// sumo.log) into NativeMetrics; src/parking/sumo_native.cpp runs SUMO and calls these.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "parking/sumo_native.hpp"

namespace afada::parking {

struct Trip {
  double depart_s = -1.0, depart_delay_s = 0.0, arrival_s = -1.0;
  int reroutes = 0;
};

struct SummaryStep {
  double t_s = 0.0;
  int waiting = 0, running = 0;
};

struct NativeOutputs {
  std::map<std::string, Trip> trips;
  std::vector<Stay> stays;
  std::vector<SummaryStep> summary;
  std::string log;  // sumo.log
};

// Reads the output files of the run in `dir`, filling the counts SUMO reports into `m`.
NativeOutputs read_outputs(const std::filesystem::path& dir, NativeMetrics& m);
// timeline.csv: parked and waiting vehicles over time.
std::string timeline_csv(const NativeOutputs& o, double end_s);
// The metrics of the run from its outputs, over the demand window [0, demand_end_s).
void summarise(const NativeOutputs& o, double demand_end_s, NativeMetrics& m);

}  // namespace afada::parking
