#include "stats/mann_whitney.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

#include "stats/summary.hpp"

namespace afada {
namespace {

// The exact distribution costs O((n1 n2)^2 / 2) time; beyond this the caller wants the
// normal approximation anyway (49 * 49 < 10,000 keeps mann_whitney_u's own use inside).
constexpr double kExactMaxProduct = 10'000;

void require_no_nan(std::span<const double> v, const char* what) {
  for (double x : v) {
    if (std::isnan(x)) throw std::invalid_argument(std::string(what) + " contains NaN");
  }
}

void require_valid_u(double u, std::size_t n1, std::size_t n2, const char* who) {
  if (n1 == 0 || n2 == 0) throw std::invalid_argument(std::string(who) + ": sample sizes must be positive");
  const double max_u = static_cast<double>(n1) * static_cast<double>(n2);
  if (!(u >= 0 && u <= max_u)) {
    throw std::invalid_argument(std::string(who) + ": U = " + std::to_string(u) + " is outside [0, n1 n2] = [0, " +
                                std::to_string(max_u) + "]");
  }
}

// Continuity-corrected normal score of u1, signed as u1 - n1 n2 / 2; 0 when sigma is 0.
double normal_z(double u1, std::size_t n1, std::size_t n2, double tie_term) {
  const double d1 = static_cast<double>(n1);
  const double d2 = static_cast<double>(n2);
  const double n = d1 + d2;
  const double variance = d1 * d2 / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
  // All values tied makes the variance exactly 0 (n^3 - n = n(n-1)(n+1) divides exactly).
  if (variance <= 0) return 0;
  const double deviation = u1 - d1 * d2 / 2.0;
  const double corrected = std::max(0.0, std::abs(deviation) - 0.5);
  return std::copysign(corrected / std::sqrt(variance), deviation);
}

double two_tailed_normal_p(double z) { return std::min(1.0, std::erfc(std::abs(z) / std::sqrt(2.0))); }

// P(U <= u_max) under the null for untied samples of sizes n1, n2. Recurrence on the
// largest pooled value: it belongs to a with probability i/(i+j), and then beats all j
// values of b (U grows by j), or to b with probability j/(i+j) (U unchanged):
//   P_{i,j}(u) = i/(i+j) P_{i-1,j}(u-j) + j/(i+j) P_{i,j-1}(u),   P_{0,j} = P_{i,0} = [u = 0].
// Probabilities rather than counts: counts reach C(98, 49) ~ 3e28, beyond exact doubles,
// and every step here is a convex combination of non-negative terms, so the small tail
// probabilities that decide p keep their relative precision. Only u <= u_max is needed.
double null_cdf(std::size_t u_max, std::size_t n1, std::size_t n2) {
  const std::size_t width = u_max + 1;
  // prev[j * width + u] = P_{i-1,j}(u), cur the same for i.
  std::vector<double> prev((n2 + 1) * width, 0.0);
  for (std::size_t j = 0; j <= n2; ++j) prev[j * width] = 1.0;
  std::vector<double> cur(prev.size(), 0.0);
  for (std::size_t i = 1; i <= n1; ++i) {
    std::fill(cur.begin(), cur.end(), 0.0);
    cur[0] = 1.0;  // j = 0
    for (std::size_t j = 1; j <= n2; ++j) {
      const double from_a = static_cast<double>(i) / static_cast<double>(i + j);
      const double from_b = 1.0 - from_a;
      double* out = &cur[j * width];
      const double* same_j = &prev[j * width];
      const double* prev_j = &cur[(j - 1) * width];
      for (std::size_t u = 0; u < width; ++u) {
        out[u] = from_b * prev_j[u] + (u >= j ? from_a * same_j[u - j] : 0.0);
      }
    }
    std::swap(prev, cur);
  }
  double cdf = 0;
  for (std::size_t u = 0; u < width; ++u) cdf += prev[n2 * width + u];
  return cdf;
}

}  // namespace

double mann_whitney_p_normal(double u, std::size_t n1, std::size_t n2, double tie_term) {
  require_valid_u(u, n1, n2, "mann_whitney_p_normal");
  const double n = static_cast<double>(n1 + n2);
  if (!(tie_term >= 0 && tie_term <= n * n * n - n)) {
    throw std::invalid_argument("mann_whitney_p_normal: tie term " + std::to_string(tie_term) +
                                " is outside [0, n^3 - n]");
  }
  return two_tailed_normal_p(normal_z(u, n1, n2, tie_term));
}

double mann_whitney_p_exact(double u, std::size_t n1, std::size_t n2) {
  require_valid_u(u, n1, n2, "mann_whitney_p_exact");
  const double product = static_cast<double>(n1) * static_cast<double>(n2);
  if (product > kExactMaxProduct) {
    throw std::invalid_argument("mann_whitney_p_exact: n1 n2 = " + std::to_string(product) +
                                " is too large for the exact distribution; use mann_whitney_p_normal");
  }
  const double u_min = std::min(u, product - u);
  // The distribution is symmetric in (n1, n2); the smaller as n2 keeps the table small.
  const double cdf = null_cdf(static_cast<std::size_t>(std::floor(u_min)), std::max(n1, n2), std::min(n1, n2));
  return std::min(1.0, 2.0 * cdf);
}

MannWhitneyResult mann_whitney_u(std::span<const double> a, std::span<const double> b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("Mann-Whitney U test: both samples must be non-empty");
  require_no_nan(a, "Mann-Whitney U test: sample a");
  require_no_nan(b, "Mann-Whitney U test: sample b");

  MannWhitneyResult r;
  r.n1 = a.size();
  r.n2 = b.size();

  // Pooled sample, sorted; second = true for values of a.
  std::vector<std::pair<double, bool>> pooled;
  pooled.reserve(r.n1 + r.n2);
  for (double x : a) pooled.emplace_back(x, true);
  for (double x : b) pooled.emplace_back(x, false);
  std::sort(pooled.begin(), pooled.end());

  // Walk groups of equal values: positions [first, last) share the mid-rank
  // (first + 1 + last) / 2 (ranks are 1-based).
  double rank_sum_a = 0;
  for (std::size_t first = 0; first < pooled.size();) {
    std::size_t last = first;
    std::size_t in_a = 0;
    while (last < pooled.size() && pooled[last].first == pooled[first].first) {
      if (pooled[last].second) ++in_a;
      ++last;
    }
    const double mid_rank = static_cast<double>(first + 1 + last) / 2.0;
    rank_sum_a += static_cast<double>(in_a) * mid_rank;
    const double t = static_cast<double>(last - first);
    r.tie_term += t * t * t - t;
    first = last;
  }
  r.ties = r.tie_term > 0;

  const double d1 = static_cast<double>(r.n1);
  const double d2 = static_cast<double>(r.n2);
  r.u1 = rank_sum_a - d1 * (d1 + 1.0) / 2.0;
  r.u2 = d1 * d2 - r.u1;
  r.u = std::min(r.u1, r.u2);
  r.z = normal_z(r.u1, r.n1, r.n2, r.tie_term);
  r.exact = !r.ties && r.n1 < kMannWhitneyExactBelow && r.n2 < kMannWhitneyExactBelow;
  r.p = r.exact ? mann_whitney_p_exact(r.u, r.n1, r.n2) : two_tailed_normal_p(r.z);
  r.median1 = stats::median(std::vector<double>(a.begin(), a.end()));
  r.median2 = stats::median(std::vector<double>(b.begin(), b.end()));
  return r;
}

}  // namespace afada
