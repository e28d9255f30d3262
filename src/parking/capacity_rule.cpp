#include "parking/capacity_rule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace afada::parking {

double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return 0.0;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0.0 ? sxy / sxx : 0.0;
}

QueueVerdict judge_queue(const std::vector<QueueSample>& samples, double window_end_s, double rate_per_h,
                         const CapacityRule& rule) {
  QueueVerdict v;
  const double from_s = window_end_s * (1.0 - rule.last_part);
  double sum = 0.0;
  std::size_t n = 0;
  std::vector<double> t_h, q;
  for (const QueueSample& s : samples) {
    if (s.t_s > window_end_s) break;
    sum += s.queued;
    ++n;
    v.max = std::max(v.max, s.queued);
    v.end = s.queued;
    if (s.t_s >= from_s) {
      t_h.push_back(s.t_s / 3600.0);
      q.push_back(s.queued);
    }
  }
  if (n > 0) v.mean = sum / static_cast<double>(n);
  v.slope_per_h = least_squares_slope(t_h, q);
  double last = 0.0;
  for (double x : q) last += x;
  v.last_mean = q.empty() ? 0.0 : last / static_cast<double>(q.size());
  const double expected = rate_per_h * window_end_s / 3600.0;  // arrivals in the window
  const bool rising = v.slope_per_h > rule.growth_share * rate_per_h &&
                      v.last_mean >= std::max(rule.min_queue, rule.min_queue_share * expected);
  const bool backlog = v.last_mean >= std::max(rule.min_queue, rule.backlog_share * expected);
  v.growing = rising || backlog;
  return v;
}

CapacityDecision decide_capacity(const std::vector<RunVerdict>& runs) {
  std::map<double, std::pair<std::size_t, std::size_t>> by_rate;  // rate -> (runs, unbounded)
  for (const RunVerdict& r : runs) {
    auto& [all, bad] = by_rate[r.rate_per_h];
    ++all;
    bad += r.bounded() ? 0 : 1;
  }
  CapacityDecision d;
  for (const auto& [rate, counts] : by_rate) {
    if (counts.second > 0) {
      d.first_unbounded_per_h = rate;
      break;
    }
    d.capacity_per_h = rate;
  }
  if (by_rate.empty()) {
    d.decided = "no runs";
  } else if (!d.first_unbounded_per_h) {
    d.decided = fmt::format("every run bounded up to the highest rate studied, {}/h: the capacity is at least that",
                            *d.capacity_per_h);
  } else {
    const auto& [all, bad] = by_rate[*d.first_unbounded_per_h];
    d.decided = d.capacity_per_h
                    ? fmt::format("every run bounded up to {}/h; at {}/h {} of {} runs grew or gridlocked",
                                  *d.capacity_per_h, *d.first_unbounded_per_h, bad, all)
                    : fmt::format(
                          "already at the lowest rate studied, {}/h, {} of {} runs grew or gridlocked: the "
                          "capacity is below it",
                          *d.first_unbounded_per_h, bad, all);
  }
  return d;
}

std::string rule_text(const CapacityRule& rule) {
  return fmt::format(
      "A run's entry queue (vehicles waiting outside, sampled every minute of the demand window) grows when its "
      "least-squares slope over the last {:g}% of the window exceeds {:g}% of the demand rate and its mean there is "
      "at least {:g} vehicles and {:g}% of the arrivals the window expects (rate x window), or when that mean is at "
      "least {:g}% of those arrivals whatever its slope (a backlog). A run is gridlocked when a knot is still open or "
      "a vehicle stuck at the end (afada), "
      "or when SUMO teleported a vehicle (native). A run is bounded when neither. The capacity of a method is the "
      "highest demand rate at which, and at every lower rate studied, every seed's run is bounded.",
      rule.last_part * 100.0, rule.growth_share * 100.0, rule.min_queue, rule.min_queue_share * 100.0,
      rule.backlog_share * 100.0);
}

}  // namespace afada::parking
