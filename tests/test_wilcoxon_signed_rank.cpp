// The Wilcoxon signed-rank test (stats/wilcoxon_signed_rank.hpp): R's documented
// example, the exact p against a brute force over every sign, and the normal
// approximation's conventions (zeros dropped, ties, symmetry).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "stats/wilcoxon_signed_rank.hpp"

namespace afada {
namespace {

std::vector<double> differences(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i) d.push_back(a[i] - b[i]);
  return d;
}

// R's ?wilcox.test example (Hollander & Wolfe, depression scores before and after):
// wilcox.test(x, y, paired = TRUE) gives V = 40, p-value = 0.03906.
TEST(WilcoxonSignedRank, RsDocumentedExample) {
  const std::vector<double> x{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const SignedRankResult r = wilcoxon_signed_rank(differences(x, y));
  EXPECT_DOUBLE_EQ(r.w_plus, 40.0);
  EXPECT_EQ(r.n, 9U);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, 0.03906, 5e-6);
  EXPECT_NEAR(signed_rank_p_lower(r), 1.0 - 0.03906 / 2.0, 5e-6);  // x tends to be larger, not smaller
}

// The exact p equals the share of the 2^n sign patterns whose W+ is at least as far
// from its mean, counted by brute force.
TEST(WilcoxonSignedRank, ExactPIsTheShareOfSignPatternsAsExtreme) {
  const std::vector<double> d{-0.3, 1.1, 2.5, -4.0, 5.2, 6.1, -0.7, 8.4, 9.9, 10.5, 12.0, -13.5};
  const SignedRankResult r = wilcoxon_signed_rank(d);
  ASSERT_TRUE(r.exact);
  const std::size_t n = d.size();
  const double total = static_cast<double>(n * (n + 1) / 2);
  const double observed = std::min(r.w_plus, total - r.w_plus);
  std::uint64_t as_extreme = 0;
  for (std::uint64_t signs = 0; signs < (std::uint64_t{1} << n); ++signs) {
    double w = 0;  // ranks are 1..n in order of |d|; only their sum matters here
    for (std::size_t k = 0; k < n; ++k) w += (signs >> k & 1U) ? static_cast<double>(k + 1) : 0.0;
    as_extreme += std::min(w, total - w) <= observed ? 1 : 0;
  }
  EXPECT_NEAR(r.p, static_cast<double>(as_extreme) / static_cast<double>(std::uint64_t{1} << n), 1e-12);
}

TEST(WilcoxonSignedRank, ZerosAreDroppedAndTiesUseTheNormalApproximation) {
  const SignedRankResult plain = wilcoxon_signed_rank(std::vector<double>{-1, -2, -2, -3, 4, -5, -6, -6});
  EXPECT_FALSE(plain.exact);  // ties
  EXPECT_EQ(plain.n, 8U);
  EXPECT_DOUBLE_EQ(plain.w_plus, 5.0);  // the ranks of 1, 2, 2, 3, 4, 5, 6, 6: 1, 2.5, 2.5, 4, 5, 6, 7.5, 7.5
  EXPECT_DOUBLE_EQ(plain.tie_term, 12.0);
  const double sigma = std::sqrt(8.0 * 9.0 * 17.0 / 24.0 - 12.0 / 48.0);
  EXPECT_NEAR(plain.z, -(18.0 - 5.0 - 0.5) / sigma, 1e-12);
  EXPECT_NEAR(plain.p, std::erfc(std::abs(plain.z) / std::sqrt(2.0)), 1e-12);
  EXPECT_LT(signed_rank_p_lower(plain), 0.05);
  const SignedRankResult zeros = wilcoxon_signed_rank(std::vector<double>{0, -1, -2, -2, 0, -3, 4, -5, -6, -6});
  EXPECT_EQ(zeros.zeros, 2U);
  EXPECT_DOUBLE_EQ(zeros.w_plus, plain.w_plus);
  EXPECT_DOUBLE_EQ(zeros.p, plain.p);
}

TEST(WilcoxonSignedRank, NoDifferenceAtAllIsNoEvidence) {
  const SignedRankResult r = wilcoxon_signed_rank(std::vector<double>{0, 0, 0});
  EXPECT_EQ(r.n, 0U);
  EXPECT_DOUBLE_EQ(r.p, 1.0);
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(std::vector<double>{-3, 3, -1, 1, -2, 2}).p, 1.0);  // symmetric
  EXPECT_THROW(wilcoxon_signed_rank(std::vector<double>{1, NAN}), std::invalid_argument);
}

}  // namespace
}  // namespace afada
