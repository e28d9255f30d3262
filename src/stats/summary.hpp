// Summaries of a sample: count, minimum, maximum, mean, median and quantiles, with
// one quantile definition for the whole tree to use (Hyndman and Fan's type 7, the
// default of R and of numpy: linear interpolation between order statistics).
#pragma once

#include <cstddef>
#include <vector>

namespace afada::stats {

// The p-quantile (0 <= p <= 1) of `sample` (any order; not empty): with the values
// sorted x[0] <= ... <= x[n-1] and h = (n - 1) p, x[floor h] + (h - floor h)
// (x[floor h + 1] - x[floor h]). p = 0.5 is the median (the middle value, or the
// mean of the two middle ones). std::invalid_argument for an empty sample or p
// outside [0, 1].
double quantile(std::vector<double> sample, double p);

struct Summary {
  std::size_t n = 0;
  double min = 0.0, max = 0.0, mean = 0.0, median = 0.0;  // all 0 when n == 0
};
Summary summarize(const std::vector<double>& sample);

}  // namespace afada::stats
