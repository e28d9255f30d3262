#include "experiments/run_record.hpp"

#include <algorithm>

#include "parking/parking_report.hpp"

namespace afada {

bool is_parking_run(const Scenario& s) {
  return s.parking || std::any_of(s.vehicles.begin(), s.vehicles.end(),
                                  [](const VehicleSpec& v) { return v.park != BaySearch::None; });
}

void reserve_run_record(OutputFiles& out, const std::filesystem::path& dir, const Scenario& s,
                        const std::string& option) {
  out.reserve(dir / "metrics.json", option);
  out.reserve(dir / "moves.csv", option);
  if (is_parking_run(s)) {
    out.reserve(dir / "occupancy.csv", option);
    out.reserve(dir / "occupancy.svg", option);
  }
}

RunRecord run_record(const TrafficRun& run, const TrafficReportInfo& info) {
  RunRecord r;
  r.metrics = traffic_metrics(run, info);
  r.parking = is_parking_run(run.scenario());
  if (r.parking) r.metrics["parking"] = parking::parking_metrics(run);
  return r;
}

void add_run_record(OutputFiles& out, const std::filesystem::path& dir, const TrafficRun& run, const RunRecord& r) {
  if (r.parking) {
    out.add(dir / "occupancy.csv", parking::occupancy_csv(run));
    out.add(dir / "occupancy.svg", parking::occupancy_svg(run));
  }
  out.add(dir / "metrics.json", r.metrics.dump(2) + "\n");
  out.add(dir / "moves.csv", moves_csv(run));
}

std::string run_summary(const TrafficRun& run, const TrafficReportInfo& info, const RunRecord& r) {
  return traffic_summary(run, info) + (r.parking ? parking::parking_summary(r.metrics["parking"]) : std::string());
}

}  // namespace afada
