// Mann–Whitney U test: U against direct pair counting, exact p against a brute-force
// enumeration of every split of the pooled sample, tied p against the variance of that
// enumeration, textbook critical values, worked examples, symmetry, error paths, and the
// (U, n1, n2, P) triples the paper reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "stats/mann_whitney.hpp"
#include "stats/summary.hpp"

namespace afada {
namespace {

using stats::median;

// ---- Oracles that share nothing with the implementation (no ranks, no recurrence) ----

// U1 by its definition: pairs (x in a, y in b) with x > y, plus half the ties.
double pair_count_u1(const std::vector<double>& a, const std::vector<double>& b) {
  double u = 0;
  for (double x : a) {
    for (double y : b) u += x > y ? 1.0 : (x == y ? 0.5 : 0.0);
  }
  return u;
}

// U1 for every one of the C(n, n1) ways to choose which pooled values form sample a.
std::vector<double> u1_of_every_split(const std::vector<double>& pooled, std::size_t n1) {
  const std::size_t n = pooled.size();
  std::vector<double> all;
  for (std::uint32_t mask = 0; mask < (1U << n); ++mask) {
    if (static_cast<std::size_t>(std::popcount(mask)) != n1) continue;
    std::vector<double> a;
    std::vector<double> b;
    for (std::size_t k = 0; k < n; ++k) ((mask >> k) & 1U ? a : b).push_back(pooled[k]);
    all.push_back(pair_count_u1(a, b));
  }
  return all;
}

std::vector<double> concat(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> pooled = a;
  pooled.insert(pooled.end(), b.begin(), b.end());
  return pooled;
}

// n distinct values in random order (a shuffled, scaled 0..n-1).
std::vector<double> distinct_values(std::size_t n, Rng& rng) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(0.7 * static_cast<double>(k) - 3.0);
  for (std::size_t k = n; k > 1; --k) std::swap(v[k - 1], v[rng.below(k)]);
  return v;
}

// n values from {0, 1, 2, 3}: ties are the rule.
std::vector<double> tied_values(std::size_t n, Rng& rng) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(static_cast<double>(rng.below(4)));
  return v;
}

MannWhitneyResult u_test(const std::vector<double>& a, const std::vector<double>& b) { return mann_whitney_u(a, b); }

// ---- U itself ----

TEST(MannWhitney, UMatchesPairCountingAndU1PlusU2IsN1N2) {
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed, StreamPurpose::Test);
    const std::size_t n1 = 1 + rng.below(40);
    const std::size_t n2 = 1 + rng.below(40);
    const bool tied = seed % 2 == 0;
    const std::vector<double> a = tied ? tied_values(n1, rng) : distinct_values(n1, rng);
    const std::vector<double> b = tied ? tied_values(n2, rng) : distinct_values(n2, rng);
    const MannWhitneyResult r = u_test(a, b);
    EXPECT_EQ(r.n1, n1);
    EXPECT_EQ(r.n2, n2);
    EXPECT_DOUBLE_EQ(r.u1, pair_count_u1(a, b)) << "seed " << seed;
    EXPECT_DOUBLE_EQ(r.u2, pair_count_u1(b, a)) << "seed " << seed;
    EXPECT_DOUBLE_EQ(r.u1 + r.u2, static_cast<double>(n1 * n2));
    EXPECT_DOUBLE_EQ(r.u, std::min(r.u1, r.u2));
    EXPECT_GE(r.p, 0.0);
    EXPECT_LE(r.p, 1.0);
  }
}

// ---- Exact p ----

TEST(MannWhitney, ExactPMatchesBruteForceOverAllSplitsWithoutTies) {
  std::vector<std::pair<std::size_t, std::size_t>> sizes;
  for (std::size_t n1 = 1; n1 <= 6; ++n1) {
    for (std::size_t n2 = 1; n2 <= 6; ++n2) sizes.emplace_back(n1, n2);
  }
  sizes.insert(sizes.end(), {{7, 7}, {2, 11}, {9, 4}});
  for (const auto& [n1, n2] : sizes) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      Rng rng(seed, StreamPurpose::Test, n1 * 100 + n2);
      const std::vector<double> pooled = distinct_values(n1 + n2, rng);
      const std::vector<double> a(pooled.begin(), pooled.begin() + static_cast<std::ptrdiff_t>(n1));
      const std::vector<double> b(pooled.begin() + static_cast<std::ptrdiff_t>(n1), pooled.end());
      const MannWhitneyResult r = u_test(a, b);
      const double u_min = std::min(pair_count_u1(a, b), pair_count_u1(b, a));
      const std::vector<double> all = u1_of_every_split(pooled, n1);
      double at_most = 0;
      for (double u : all) at_most += u <= u_min ? 1.0 : 0.0;
      const double expected = std::min(1.0, 2.0 * at_most / static_cast<double>(all.size()));
      ASSERT_TRUE(r.exact);
      EXPECT_FALSE(r.ties);
      EXPECT_NEAR(r.p, expected, 1e-12) << n1 << "+" << n2 << " seed " << seed;
      EXPECT_NEAR(mann_whitney_p_exact(u_min, n1, n2), expected, 1e-12);
    }
  }
}

// n1 = n2 = 5: the number of arrangements with U = 0, 1, 2, 3 is the number of partitions
// of U into at most 5 parts of at most 5: 1, 1, 2 (2, 1+1), 3 (3, 2+1, 1+1+1), out of
// C(10, 5) = 252. So p(U=2) = 2 * 4/252 and p(U=3) = 2 * 7/252.
TEST(MannWhitney, SmallExampleByHand) {
  // Pooled ranks 1..10; a holds ranks 1, 2, 3, 5, 6: R1 = 17, U1 = 17 - 15 = 2.
  const MannWhitneyResult r = u_test({1, 2, 3, 5, 6}, {4, 7, 8, 9, 10});
  EXPECT_DOUBLE_EQ(r.u1, 2.0);
  EXPECT_DOUBLE_EQ(r.u2, 23.0);
  EXPECT_DOUBLE_EQ(r.u, 2.0);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, 8.0 / 252.0, 1e-14);
  EXPECT_LT(r.z, 0.0);  // a tends to be smaller
  EXPECT_DOUBLE_EQ(r.median1, 3.0);
  EXPECT_DOUBLE_EQ(r.median2, 8.0);
  EXPECT_NEAR(mann_whitney_p_exact(3, 5, 5), 14.0 / 252.0, 1e-14);
  EXPECT_NEAR(mann_whitney_p_exact(22, 5, 5), 14.0 / 252.0, 1e-14);  // U2 of the same split
}

// Classical tables of critical U (two-tailed, alpha = 0.05): the largest U with p <= 0.05.
TEST(MannWhitney, TextbookCriticalValuesAtTwoTailedFivePercent) {
  struct Row {
    std::size_t n1, n2;
    double critical_u;
  };
  for (const Row row :
       {Row{5, 5, 2}, Row{6, 6, 5}, Row{7, 7, 8}, Row{8, 8, 13}, Row{5, 10, 8}, Row{10, 10, 23}, Row{20, 20, 127}}) {
    EXPECT_LE(mann_whitney_p_exact(row.critical_u, row.n1, row.n2), 0.05) << row.n1 << "+" << row.n2;
    EXPECT_GT(mann_whitney_p_exact(row.critical_u + 1, row.n1, row.n2), 0.05) << row.n1 << "+" << row.n2;
  }
}

TEST(MannWhitney, ExactPAtTheMeanIsOne) {
  EXPECT_DOUBLE_EQ(mann_whitney_p_exact(12.5, 5, 5), 1.0);
  EXPECT_DOUBLE_EQ(u_test({1}, {2}).p, 1.0);  // U = 0 of 1: P(U <= 0) = 1/2
}

// ---- Normal approximation ----

// The permutation variance of U1 given the tie pattern is exactly the tie-corrected
// formula; here it comes from enumerating every split, and p from it by hand.
TEST(MannWhitney, TiedPUsesTheVarianceOfAllSplits) {
  for (std::size_t n1 = 2; n1 <= 6; ++n1) {
    for (std::size_t n2 = 2; n2 <= 7; ++n2) {
      for (std::uint64_t seed = 0; seed < 3; ++seed) {
        Rng rng(seed, StreamPurpose::Test, 1000 + n1 * 100 + n2);
        const std::vector<double> a = tied_values(n1, rng);
        const std::vector<double> b = tied_values(n2, rng);
        const MannWhitneyResult r = u_test(a, b);
        const std::vector<double> all = u1_of_every_split(concat(a, b), n1);
        double mean = 0;
        for (double u : all) mean += u;
        mean /= static_cast<double>(all.size());
        double variance = 0;
        for (double u : all) variance += (u - mean) * (u - mean);
        variance /= static_cast<double>(all.size());
        ASSERT_NEAR(mean, static_cast<double>(n1 * n2) / 2.0, 1e-9);
        if (!r.ties) continue;  // rare: all values distinct, exact p (tested above)
        EXPECT_FALSE(r.exact);
        const double deviation = std::max(0.0, std::abs(pair_count_u1(a, b) - mean) - 0.5);
        const double expected = variance < 1e-12 ? 1.0 : std::erfc(deviation / std::sqrt(variance) / std::sqrt(2.0));
        EXPECT_NEAR(r.p, expected, 1e-9) << n1 << "+" << n2 << " seed " << seed;
      }
    }
  }
}

// a = {1, 2, 2, 3}, b = {2, 3, 4, 4, 5}; pooled sorted 1a 2a 2a 2b 3a 3b 4b 4b 5b, n = 9.
// Mid-ranks: 1 -> 1, 2 -> (2+3+4)/3 = 3, 3 -> 5.5, 4 -> 7.5, 5 -> 9.
// R1 = 1 + 3 + 3 + 5.5 = 12.5, U1 = 12.5 - 4*5/2 = 2.5, U2 = 20 - 2.5 = 17.5.
// Ties: t = 3, 2, 2: sum(t^3 - t) = 24 + 6 + 6 = 36.
// sigma^2 = 20/12 * (10 - 36/72) = 15.8333..., sigma = 3.979112129.
// z = -(|2.5 - 10| - 0.5) / sigma = -7 / 3.979112129 = -1.759186415.
// p = 2 (1 - Phi(1.759186415)) = 0.07854585095.
TEST(MannWhitney, TiedNormalApproximationByHand) {
  const MannWhitneyResult r = u_test({1, 2, 2, 3}, {2, 3, 4, 4, 5});
  EXPECT_DOUBLE_EQ(r.u1, 2.5);
  EXPECT_DOUBLE_EQ(r.u2, 17.5);
  EXPECT_DOUBLE_EQ(r.u, 2.5);
  EXPECT_DOUBLE_EQ(r.tie_term, 36.0);
  EXPECT_TRUE(r.ties);
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.z, -1.759186414825121, 1e-12);
  EXPECT_NEAR(r.p, 0.0785458509511907, 1e-12);
  EXPECT_DOUBLE_EQ(r.median1, 2.0);
  EXPECT_DOUBLE_EQ(r.median2, 4.0);
  EXPECT_NEAR(mann_whitney_p_normal(2.5, 4, 5, 36), r.p, 1e-15);
  EXPECT_NEAR(mann_whitney_p_normal(17.5, 4, 5, 36), r.p, 1e-15);
}

// a = 0..59, b = 20.5..79.5 (60 each, no ties, so past the exact threshold). a = k beats
// the k - 20 values of b below it: U1 = 1 + 2 + ... + 39 = 780, mean 1800,
// sigma^2 = 3600 * 121 / 12 = 36300, z = -(1020 - 0.5) / 190.5255888 = -5.350987268,
// p = erfc(5.350987268 / sqrt 2) = 8.747567723e-8.
TEST(MannWhitney, LargeSamplesUseTheNormalApproximation) {
  std::vector<double> a;
  std::vector<double> b;
  for (int k = 0; k < 60; ++k) {
    a.push_back(k);
    b.push_back(k + 20.5);
  }
  const MannWhitneyResult r = u_test(a, b);
  EXPECT_FALSE(r.exact);
  EXPECT_FALSE(r.ties);
  EXPECT_DOUBLE_EQ(r.u1, 780.0);
  EXPECT_NEAR(r.z, -5.350987267625668, 1e-12);
  EXPECT_NEAR(r.p / 8.747567722893554e-08, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.median1, 29.5);
  EXPECT_DOUBLE_EQ(r.median2, 50.0);  // (49.5 + 50.5) / 2
}

TEST(MannWhitney, ExactBelowFiftyEachWithoutTies) {
  Rng rng(7, StreamPurpose::Test);
  const std::vector<double> pooled = distinct_values(109, rng);
  const auto sample = [&](std::size_t from, std::size_t count) {
    return std::vector<double>(pooled.begin() + static_cast<std::ptrdiff_t>(from),
                               pooled.begin() + static_cast<std::ptrdiff_t>(from + count));
  };
  EXPECT_TRUE(u_test(sample(0, 49), sample(49, 49)).exact);
  EXPECT_FALSE(u_test(sample(0, 50), sample(50, 10)).exact);
  EXPECT_FALSE(u_test(sample(0, 10), sample(10, 50)).exact);
  EXPECT_FALSE(u_test({1, 2, 2}, {3, 4}).exact);  // ties
}

// ---- Symmetry and degenerate samples ----

TEST(MannWhitney, SwappingSamplesKeepsUAndP) {
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    Rng rng(seed, StreamPurpose::Test, 2);
    const std::size_t n1 = 1 + rng.below(60);
    const std::size_t n2 = 1 + rng.below(60);
    const bool tied = seed % 2 == 0;
    const std::vector<double> pooled = tied ? tied_values(n1 + n2, rng) : distinct_values(n1 + n2, rng);
    const std::vector<double> a(pooled.begin(), pooled.begin() + static_cast<std::ptrdiff_t>(n1));
    const std::vector<double> b(pooled.begin() + static_cast<std::ptrdiff_t>(n1), pooled.end());
    const MannWhitneyResult ab = u_test(a, b);
    const MannWhitneyResult ba = u_test(b, a);
    EXPECT_DOUBLE_EQ(ab.u, ba.u) << "seed " << seed;
    EXPECT_DOUBLE_EQ(ab.u1, ba.u2);
    EXPECT_DOUBLE_EQ(ab.z, -ba.z);
    EXPECT_NEAR(ab.p, ba.p, 1e-13) << "seed " << seed;
    EXPECT_EQ(ab.exact, ba.exact);
    EXPECT_DOUBLE_EQ(ab.median1, ba.median2);
  }
}

TEST(MannWhitney, AllValuesEqualGivesPOne) {
  const MannWhitneyResult r = u_test({3, 3, 3}, {3, 3});
  EXPECT_DOUBLE_EQ(r.u, 3.0);
  EXPECT_DOUBLE_EQ(r.tie_term, 120.0);  // 5^3 - 5
  EXPECT_TRUE(r.ties);
  EXPECT_DOUBLE_EQ(r.z, 0.0);
  EXPECT_DOUBLE_EQ(r.p, 1.0);
  EXPECT_DOUBLE_EQ(mann_whitney_p_normal(3, 3, 2, 120), 1.0);
}

TEST(MannWhitney, ErrorPathsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(u_test({}, {1.0}), std::invalid_argument);
  EXPECT_THROW(u_test({1.0}, {}), std::invalid_argument);
  EXPECT_THROW(u_test({1.0, nan}, {2.0}), std::invalid_argument);
  EXPECT_THROW(u_test({1.0}, {nan, 2.0}), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(1, 0, 5), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(-0.5, 5, 5), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(25.5, 5, 5), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(nan, 5, 5), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(3, 5, 5, -1), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_normal(3, 5, 5, 991), std::invalid_argument);  // 10^3 - 10 = 990
  EXPECT_THROW(mann_whitney_p_exact(1, 5, 0), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_exact(26, 5, 5), std::invalid_argument);
  EXPECT_THROW(mann_whitney_p_exact(10, 101, 100), std::invalid_argument);  // too large to enumerate
  EXPECT_THROW(median({}), std::invalid_argument);
  EXPECT_THROW(median({1.0, nan}), std::invalid_argument);
}

TEST(MannWhitney, Median) {
  EXPECT_DOUBLE_EQ(median({5}), 5.0);
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(median({-1, 7}), 3.0);
  EXPECT_DOUBLE_EQ(median({2, 2, 9, 2}), 2.0);
}

// ---- The paper's reported triples ----

// The paper reports (U, n1, n2, P, "two-tailed"). Without the data the tie term is
// unknown; these pin our two-tailed normal p with tie_term = 0 (ties would only lower p a
// little unless the data are very coarse). They do NOT match the paper's P:
//   U=362.5 n1=26 n2=30: paper 0.24,  ours 0.657 (one-tailed 0.329) - matches neither
//   U=283.0 n1=27 n2=30: paper 0.03,  ours 0.0522 (one-tailed 0.026)
//   U=298.0 n1=25 n2=30: paper 0.08,  ours 0.196 (one-tailed 0.098) - matches neither
//   U=258.5 n1=27 n2=30: paper <0.01, ours 0.0196 (one-tailed 0.0098)
//   U=269.5 n1=18 n2=30: paper 0.5,   ours 1 (U is within 0.5 of the mean 270; one-tailed 0.5)
//   U=135.0 n1=16 n2=30: paper <0.01, ours 0.0159 (one-tailed 0.0080)
// Four of six fit one-tailed p; 0.24 and 0.08 fit neither reading without heavy ties.
TEST(MannWhitney, PaperTriplesUnderOurTwoTailedNormalApproximation) {
  struct Row {
    double u;
    std::size_t n1, n2;
    double ours;  // computed independently from the formula in the header comment
  };
  for (const Row row : {Row{362.5, 26, 30, 0.6573479658755792}, Row{283.0, 27, 30, 0.052158123272235915},
                        Row{298.0, 25, 30, 0.19598131326777746}, Row{258.5, 27, 30, 0.0196277869883037},
                        Row{269.5, 18, 30, 1.0}, Row{135.0, 16, 30, 0.015947589873490892}}) {
    EXPECT_NEAR(mann_whitney_p_normal(row.u, row.n1, row.n2), row.ours, 1e-12) << "U=" << row.u;
    const double u2 = static_cast<double>(row.n1 * row.n2) - row.u;
    EXPECT_NEAR(mann_whitney_p_normal(u2, row.n1, row.n2), row.ours, 1e-12) << "U2 of U=" << row.u;
  }
}

}  // namespace
}  // namespace afada
