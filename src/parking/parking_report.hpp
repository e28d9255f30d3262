// What a parking run measured, from the run's vehicles alone: each
// one's arrival at its entry, entry, parking, leaving its bay and leaving the lot.
// Arrivals = served + unserved (gave up, left without a bay) + queued outside +
// inside at the end, always.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/traffic_run.hpp"
#include "stats/summary.hpp"

namespace afada::parking {

struct ParkingTotals {
  std::size_t bays = 0;
  std::size_t arrivals = 0;  // reached their entry by the end
  std::size_t entered = 0;
  std::size_t parked = 0;
  std::size_t served = 0;    // parked and left
  std::size_t unserved = 0;  // left without a bay
  std::size_t queued = 0;    // outside at the end
  std::size_t inside = 0;    // in the lot at the end
  std::size_t peak_occupancy = 0;
};
ParkingTotals parking_totals(const TrafficRun& run);

// The entry queue, summed over the entries: its time-averaged and largest length.
struct EntryQueue {
  double mean = 0.0;
  long max = 0;
};
// The measures a comparison reads, typed; parking_metrics writes them with the rest.
struct ParkingMeasures {
  ParkingTotals totals;
  EntryQueue entry_queue;
  // Of the vehicles that got that far, s (n == 0: none did).
  stats::Summary time_to_find_bay_s;  // entry to parked
  stats::Summary time_bay_to_exit_s;  // leaving the bay to leaving the lot
};
ParkingMeasures parking_measures(const TrafficRun& run);

// The "parking" section of metrics.json: the totals, throughput per hour (entered,
// parked, served), the entry queue (time-averaged and largest, summed over the
// entries), time to find a bay and from the bay to the exit (mean, median, 95th
// percentile), occupancy (peak, its share of the bays, and over time: parked,
// inside and queued every kOccupancyEveryS, the rows of occupancy_csv),
// messages per vehicle.
nlohmann::ordered_json parking_metrics(const TrafficRun& run);
nlohmann::ordered_json parking_metrics(const TrafficRun& run, const ParkingMeasures& measures);

// How often the occupancy over time is sampled: a minute, fine enough for dwells
// of tens of minutes, and 240 rows for the four-hour scale run.
inline constexpr double kOccupancyEveryS = 60.0;
// The vehicles parked, inside the lot and queued outside at t_s = 0, every_s, ...
// up to the run's end.
struct OccupancySample {
  double t_s = 0.0;
  std::size_t parked = 0, inside = 0, queued = 0;
};
std::vector<OccupancySample> occupancy_over_time(const TrafficRun& run, double every_s = kOccupancyEveryS);
// The same as CSV: t_s, parked, inside, queued (outside).
std::string occupancy_csv(const TrafficRun& run, double every_s = kOccupancyEveryS);
// The same as a picture: parked and queued vehicles over time, with the bay count.
std::string occupancy_svg(const TrafficRun& run, double every_s = kOccupancyEveryS);

// Two lines for the terminal, from parking_metrics' section.
std::string parking_summary(const nlohmann::ordered_json& metrics);

}  // namespace afada::parking
