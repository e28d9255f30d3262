// When a capacity study calls a run's entry queue bounded, and a lot's capacity
// for a control method: the rule docs/capacity.md writes down, kept apart from the
// runs so that it can be tested on synthetic rows (tests/test_capacity_rule.cpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace afada::parking {

// The thresholds of the rule; every study writes the values it used. A run's queue
// is growing when either holds, both judged over the last quarter of the demand
// window (`last_part`):
// - it still grows: its least-squares slope exceeds growth_share of the demand
//   rate, and its mean is at least min_queue vehicles and min_queue_share of the
//   arrivals the window expects (rate x window), since a queue of a few cars that
//   happens to rise at the end is noise, not a backlog;
// - or it is a backlog: its mean is at least backlog_share of those arrivals,
//   whether or not it still rises (a slope over a quarter of an hour is noisy: a
//   server at load 1.3 shows one below growth_share in a few seeds in a hundred,
//   tests/test_capacity_rule.cpp).
struct CapacityRule {
  double growth_share = 0.05;      // vehicles per hour per vehicle per hour of demand
  double min_queue = 2.0;          // vehicles
  double min_queue_share = 0.025;  // an overload of 10% leaves about 7.5% of the arrivals outside by then
  double backlog_share = 0.1;
  double last_part = 0.25;
};

// The entry queue (vehicles waiting outside, over all entries) at one instant.
struct QueueSample {
  double t_s = 0.0;
  double queued = 0.0;
};

struct QueueVerdict {
  double mean = 0.0;         // over the samples in [0, window_end_s]
  double max = 0.0;          // over the same samples
  double end = 0.0;          // the last sample in the window
  double slope_per_h = 0.0;  // least squares over the last part, vehicles per hour
  double last_mean = 0.0;    // mean over the last part
  bool growing = false;      // by CapacityRule
};

// `samples` in time order (from 0, e.g. one a minute); only those at or before
// window_end_s count. A window with fewer than two samples in its last part has a
// slope of 0.
QueueVerdict judge_queue(const std::vector<QueueSample>& samples, double window_end_s, double rate_per_h,
                         const CapacityRule& rule);

// The least-squares slope of y against x (0 when x has no spread).
double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y);

// One run as the capacity decision sees it.
struct RunVerdict {
  double rate_per_h = 0.0;
  bool growing = false;     // its queue (judge_queue)
  bool gridlocked = false;  // afada: a knot still open or a vehicle stuck at the end; native: a teleport
  bool bounded() const { return !growing && !gridlocked; }
};

struct CapacityDecision {
  // The highest rate studied at which, and at every lower rate, every seed's run was
  // bounded; none when the lowest rate already failed.
  std::optional<double> capacity_per_h;
  std::optional<double> first_unbounded_per_h;  // the lowest rate with an unbounded run; none: none failed
  std::string decided;                          // how, in a sentence
};

// Rates need not be sorted or grouped; every rate of `runs` is a rate studied.
CapacityDecision decide_capacity(const std::vector<RunVerdict>& runs);

// The rule in words, with its values, for capacity.md and capacity.json.
std::string rule_text(const CapacityRule& rule);

}  // namespace afada::parking
