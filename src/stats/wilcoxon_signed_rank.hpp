// Two-tailed Wilcoxon signed-rank test for paired samples: the differences
// d_i = a_i - b_i of pairs measured under the same conditions (in the paper's
// evaluation, AFADA and self-nav in one repetition share its seed, hence its
// failures). More powerful than the rank-sum test (stats/mann_whitney.hpp) when the
// pairing removes the variation both share.
//
// Conventions (those of R's wilcox.test(a, b, paired = TRUE)):
//   zero differences are dropped (Wilcoxon's method), leaving n;
//   |d_i| are ranked, tied values getting the mean of the ranks they span;
//   W+ (R's V) is the sum of the ranks of the positive differences, W- = n(n+1)/2 - W+.
// P-value, always two-tailed:
//   exact     when no zeros were dropped, there are no ties, and n < kSignedRankExactBelow:
//             the null distribution of W+ over all 2^n equally likely signs,
//             p = min(1, 2 P(W+ <= min(W+, W-)));
//   otherwise the normal approximation, mean n(n+1)/4 and tie-corrected variance
//             n(n+1)(2n+1)/24 - sum(t^3 - t)/48, t the size of each group of tied |d|,
//             with continuity correction 0.5: z = (|W+ - mean| - 0.5) / sigma (0 when
//             |W+ - mean| <= 0.5), p = 2 (1 - Phi(|z|)).
// No non-zero difference (n = 0) gives p = 1. NaN throws std::invalid_argument.
#pragma once

#include <cstddef>
#include <span>

namespace afada {

inline constexpr std::size_t kSignedRankExactBelow = 50;

struct SignedRankResult {
  double w_plus = 0;       // sum of the ranks of the positive differences (R's V)
  std::size_t n = 0;       // non-zero differences
  std::size_t zeros = 0;   // differences of 0, dropped
  double tie_term = 0;     // sum over groups of tied |d| of t^3 - t
  double z = 0;            // continuity-corrected normal score, > 0 when a tends to be larger
  double p = 1;            // two-tailed p-value, in [0, 1]
  bool exact = false;      // p from the exact null distribution
};

// The test of the header comment over differences d_i = a_i - b_i.
SignedRankResult wilcoxon_signed_rank(std::span<const double> differences);

// P of a result at least this extreme towards "a tends to be smaller" (one-tailed):
// p / 2 when W+ is below its mean, else 1 - p / 2 (the convention of the rank-sum
// test's one-tailed P here; on that side, where it says "no evidence", it is off
// from P(W+ <= observed) by the probability of the observed value itself).
double signed_rank_p_lower(const SignedRankResult& r);

}  // namespace afada
