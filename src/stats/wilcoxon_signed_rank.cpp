#include "stats/wilcoxon_signed_rank.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace afada {
namespace {

// P(W+ <= w_max) under the null for n untied ranks 1..n: each rank is in W+ with
// probability 1/2, so the distribution is that of subset sums of {1..n}, built one
// rank at a time (probabilities, halved at each step, keep the tail's precision).
double null_cdf(std::size_t w_max, std::size_t n) {
  if (w_max >= n * (n + 1) / 2) return 1.0;  // every W+ is at most n(n+1)/2
  std::vector<double> p(w_max + 1, 0.0);
  p.front() = 1.0;
  for (std::size_t r = 1; r <= n; ++r) {
    // Downwards, so that p[w - r] is still the distribution without rank r.
    for (std::size_t w = w_max + 1; w-- > 0;) p[w] = 0.5 * (p[w] + (w >= r ? p[w - r] : 0.0));
  }
  double sum = 0.0;
  for (double x : p) sum += x;
  return sum;
}

}  // namespace

SignedRankResult wilcoxon_signed_rank(std::span<const double> differences) {
  SignedRankResult r;
  std::vector<double> d;
  for (double x : differences) {
    if (std::isnan(x)) throw std::invalid_argument("wilcoxon_signed_rank: a difference is NaN");
    if (x == 0.0) {
      ++r.zeros;
    } else {
      d.push_back(x);
    }
  }
  r.n = d.size();
  if (r.n == 0) return r;
  std::vector<std::size_t> order(r.n);
  for (std::size_t i = 0; i < r.n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  for (std::size_t i = 0; i < r.n;) {
    std::size_t j = i;
    while (j + 1 < r.n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;  // mid-rank of positions i..j
    const auto t = static_cast<double>(j - i + 1);
    r.tie_term += t * t * t - t;
    for (std::size_t k = i; k <= j; ++k) {
      if (d[order[k]] > 0) r.w_plus += rank;
    }
    i = j + 1;
  }
  const auto n = static_cast<double>(r.n);
  const double mean = n * (n + 1.0) / 4.0;
  const double variance = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - r.tie_term / 48.0;
  if (variance > 0) {
    const double deviation = r.w_plus - mean;
    r.z = std::copysign(std::max(0.0, std::abs(deviation) - 0.5) / std::sqrt(variance), deviation);
  }
  if (r.zeros == 0 && r.tie_term == 0 && r.n < kSignedRankExactBelow) {
    const double lower = std::min(r.w_plus, n * (n + 1.0) / 2.0 - r.w_plus);
    r.p = std::min(1.0, 2.0 * null_cdf(static_cast<std::size_t>(std::floor(lower)), r.n));
    r.exact = true;
  } else {
    r.p = variance > 0 ? std::min(1.0, std::erfc(std::abs(r.z) / std::sqrt(2.0))) : 1.0;
  }
  return r;
}

double signed_rank_p_lower(const SignedRankResult& r) {
  const auto n = static_cast<double>(r.n);
  return r.w_plus < n * (n + 1.0) / 4.0 ? r.p / 2.0 : 1.0 - r.p / 2.0;
}

}  // namespace afada
