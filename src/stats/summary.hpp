// Summaries of a sample: count, minimum, maximum, mean and quantiles, with one
// quantile definition for the whole tree (Hyndman and Fan's type 7, the default of R
// and of numpy: linear interpolation between order statistics), and one JSON spelling
// of a summary. Every report, table and box plot takes its medians and quantiles here.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace afada::stats {

// The p-quantile (0 <= p <= 1) of `sample` (any order; not empty): with the values
// sorted x[0] <= ... <= x[n-1] and h = (n - 1) p, x[floor h] + (h - floor h)
// (x[floor h + 1] - x[floor h]). p = 0.5 is the median (the middle value, or the
// mean of the two middle ones). std::invalid_argument for an empty sample, a NaN in
// it, or p outside [0, 1].
double quantile(std::vector<double> sample, double p);
inline double median(std::vector<double> sample) { return quantile(std::move(sample), 0.5); }

struct Summary {
  std::size_t n = 0;
  // All 0 when n == 0. q1, median, q3 and p95 are quantile() at 0.25, 0.5, 0.75, 0.95.
  double min = 0.0, max = 0.0, mean = 0.0, q1 = 0.0, median = 0.0, q3 = 0.0, p95 = 0.0;
};
// std::invalid_argument for a NaN in the sample.
Summary summarize(const std::vector<double>& sample);

// The one JSON spelling of a summary: {"n", "min", "mean", "median", "p95", "max"}; for
// n == 0 every value but n is null. The unit belongs in the key that holds it
// ("time_to_find_bay_s": {...}).
nlohmann::ordered_json to_json(const Summary& s);

}  // namespace afada::stats
