#include "stats/summary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace afada::stats {

namespace {

// Type 7 on values already sorted (not empty).
double sorted_quantile(const std::vector<double>& x, double p) {
  const double h = static_cast<double>(x.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

void require_no_nan(const std::vector<double>& x) {
  if (std::any_of(x.begin(), x.end(), [](double v) { return std::isnan(v); })) {
    throw std::invalid_argument("a sample with NaN has no quantiles");
  }
}

}  // namespace

double quantile(std::vector<double> sample, double p) {
  if (sample.empty()) throw std::invalid_argument("quantile of an empty sample");
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile: p must be in [0, 1]");
  require_no_nan(sample);
  std::sort(sample.begin(), sample.end());
  return sorted_quantile(sample, p);
}

Summary summarize(const std::vector<double>& sample) {
  Summary s;
  if (sample.empty()) return s;
  require_no_nan(sample);
  std::vector<double> x = sample;
  std::sort(x.begin(), x.end());
  s.n = x.size();
  s.min = x.front();
  s.max = x.back();
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / static_cast<double>(x.size());
  s.q1 = sorted_quantile(x, 0.25);
  s.median = sorted_quantile(x, 0.5);
  s.q3 = sorted_quantile(x, 0.75);
  s.p95 = sorted_quantile(x, 0.95);
  return s;
}

nlohmann::ordered_json to_json(const Summary& s) {
  if (s.n == 0) {
    return {{"n", 0}, {"min", nullptr}, {"mean", nullptr}, {"median", nullptr}, {"p95", nullptr}, {"max", nullptr}};
  }
  return {{"n", s.n}, {"min", s.min}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

}  // namespace afada::stats
