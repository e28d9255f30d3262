// The record of one traffic run as `afada run` and `afada experiment --only` write
// it: metrics.json (experiments/traffic_report.hpp, with the "parking" section of
// parking/parking_report.hpp for a run of parking cars), moves.csv and, for such a
// run, occupancy.csv and occupancy.svg. Reserved before the run and written with
// the command's other outputs, all or nothing (core/output_files.hpp).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/output_files.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_report.hpp"
#include "sim/traffic_run.hpp"

namespace afada {

// A run of parking cars, whose measures the "parking" section gives: a lot's
// `parking:` demand, or vehicles given one by one of which one parks (`park:`).
bool is_parking_run(const Scenario& s);

// Reserves the record's files in `dir` (InputError naming `option`).
void reserve_run_record(OutputFiles& out, const std::filesystem::path& dir, const Scenario& s,
                        const std::string& option);

struct RunRecord {
  nlohmann::ordered_json metrics;  // what metrics.json holds
  bool parking = false;            // is_parking_run: metrics has "parking", and the occupancy files go with it
};
RunRecord run_record(const TrafficRun& run, const TrafficReportInfo& info);

// The record's files, for the paths reserve_run_record reserved.
void add_run_record(OutputFiles& out, const std::filesystem::path& dir, const TrafficRun& run, const RunRecord& r);

// Lines for the terminal: the traffic's, and the parking's for such a run.
std::string run_summary(const TrafficRun& run, const TrafficReportInfo& info, const RunRecord& r);

}  // namespace afada
