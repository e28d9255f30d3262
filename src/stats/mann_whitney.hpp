// Two-tailed Mann–Whitney U test (Wilcoxon rank-sum) for two independent samples, as the
// paper's evaluation reports it ("U=362.5, n1=26, n2=30, P=0.24, two-tailed").
//
// Conventions:
//   U1 = R1 - n1(n1+1)/2, R1 the rank sum of sample a in the pooled sample, tied values
//   getting the mean of the ranks they span (mid-ranks). U1 equals the number of pairs
//   (x in a, y in b) with x > y plus half the pairs with x == y.
//   U2 = n1 n2 - U1, and the reported U is min(U1, U2).
// P-value, always two-tailed:
//   exact     when there are no ties and n1, n2 < kMannWhitneyExactBelow: the null
//             distribution of U over all C(n1+n2, n1) equally likely rank assignments,
//             p = min(1, 2 P(U <= min(U1, U2)));
//   otherwise the normal approximation, mean n1 n2 / 2 and tie-corrected variance
//             sigma^2 = n1 n2 / 12 ((n+1) - sum(t^3 - t) / (n(n-1))), n = n1 + n2, t the
//             size of each group of tied values, with continuity correction 0.5:
//             z = (|U1 - n1 n2/2| - 0.5) / sigma (0 when |U1 - n1 n2/2| <= 0.5),
//             p = 2 (1 - Phi(|z|)).
// All values equal (sigma = 0) gives p = 1. Empty samples and NaN throw std::invalid_argument.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace afada {

// Exact p-values for untied samples with both sizes below this (R's wilcox.test uses the
// same rule, so results can be cross-checked there). Over all U, the normal approximation
// is off by up to 0.004 in p at n1 = n2 = 20 and 0.003 at 30 (the paper's sizes), but only
// 0.0017 at 50, where the exact distribution no longer buys anything. The exact computation
// is cheap at the limit: O(n1 n2 U) = about 3e6 additions for 49 + 49.
inline constexpr std::size_t kMannWhitneyExactBelow = 50;

struct MannWhitneyResult {
  double u = 0;         // min(u1, u2), the statistic the paper reports
  double u1 = 0;        // U of sample a: R1 - n1(n1+1)/2, in [0, n1 n2]
  double u2 = 0;        // U of sample b: n1 n2 - u1
  std::size_t n1 = 0;   // size of sample a
  std::size_t n2 = 0;   // size of sample b
  double tie_term = 0;  // sum over groups of tied values of t^3 - t; 0 without ties
  double z = 0;         // continuity-corrected normal score, > 0 when a tends to be larger
                        // (computed even when p is exact; 0 when all values are equal)
  double p = 1;         // two-tailed p-value, in [0, 1]
  bool exact = false;   // p from the exact null distribution, not the normal approximation
  bool ties = false;    // some value occurs more than once in the pooled sample
  double median1 = 0;   // median of sample a
  double median2 = 0;   // median of sample b
};

// The test of the header comment. Throws std::invalid_argument for an empty sample or NaN.
MannWhitneyResult mann_whitney_u(std::span<const double> a, std::span<const double> b);

// Two-tailed p from the normal approximation for a given U (either U1 or U2; the test is
// symmetric), with tie_term = sum(t^3 - t) as in the header comment. Lets published
// (U, n1, n2) triples be checked without the data. Throws std::invalid_argument when
// n1 or n2 is 0, u is outside [0, n1 n2], or tie_term is outside [0, n^3 - n].
double mann_whitney_p_normal(double u, std::size_t n1, std::size_t n2, double tie_term = 0);

// Two-tailed exact p for untied samples: min(1, 2 P(U <= min(u, n1 n2 - u))) under the
// null. u need not be an integer (P(U <= u) counts integers up to floor(u)). Cost grows as
// (n1 n2)^2, so n1 n2 is limited to 10,000. Throws std::invalid_argument when n1 or n2 is
// 0, n1 n2 > 10,000, or u is outside [0, n1 n2].
double mann_whitney_p_exact(double u, std::size_t n1, std::size_t n2);

}  // namespace afada
