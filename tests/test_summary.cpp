// The one quantile definition and summary of the tree (stats/summary.hpp), and the
// distributions of core/rng.hpp, against values computed by hand and by R.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "stats/summary.hpp"

namespace afada {
namespace {

TEST(Summary, QuantilesAreType7) {
  // R: quantile(c(1, 2, 4, 7, 11), c(.25, .5, .9)) = 2, 4, 9.4 (type 7, its default).
  const std::vector<double> x = {7, 1, 11, 2, 4};
  EXPECT_DOUBLE_EQ(stats::quantile(x, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(stats::quantile(x, 0.5), 4.0);
  EXPECT_DOUBLE_EQ(stats::quantile(x, 0.9), 9.4);
  EXPECT_DOUBLE_EQ(stats::quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(stats::quantile(x, 1.0), 11.0);
  EXPECT_DOUBLE_EQ(stats::quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(stats::median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(stats::median({5}), 5.0);
  EXPECT_THROW(stats::quantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW(stats::quantile({1.0}, 1.5), std::invalid_argument);
  EXPECT_THROW(stats::quantile({1.0, std::nan("")}, 0.5), std::invalid_argument);
}

TEST(Summary, EveryFigureOfASample) {
  // R: quantile(c(1, 2, 3, 10), c(.25, .5, .75, .95)) = 1.75, 2.5, 4.75, 8.95.
  const stats::Summary s = stats::summarize({3, 1, 2, 10});
  EXPECT_EQ(s.n, 4U);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 10.0);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.q1, 1.75);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.q3, 4.75);
  EXPECT_DOUBLE_EQ(s.p95, 8.95);
  EXPECT_EQ(stats::summarize({}).n, 0U);
  EXPECT_THROW(stats::summarize({std::nan("")}), std::invalid_argument);
}

TEST(Summary, OneJsonSpelling) {
  const auto j = stats::to_json(stats::summarize({3, 1, 2, 10}));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"n", "min", "mean", "median", "p95", "max"}));
  EXPECT_EQ(j["n"], 4);
  EXPECT_DOUBLE_EQ(j["p95"].get<double>(), 8.95);
  EXPECT_DOUBLE_EQ(j["median"].get<double>(), 2.5);
  const auto empty = stats::to_json(stats::summarize({}));
  EXPECT_EQ(empty.dump(), R"({"n":0,"min":null,"mean":null,"median":null,"p95":null,"max":null})");
}

TEST(RngDistributions, ExponentialAndNormalHaveTheirMoments) {
  Rng rng(7, StreamPurpose::Test);
  constexpr int kN = 200000;
  double sum = 0.0, sum_z = 0.0, sum_z2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double e = rng.exponential(30.0);
    ASSERT_GE(e, 0.0);
    sum += e;
    const double z = rng.standard_normal();
    ASSERT_TRUE(std::isfinite(z));
    sum_z += z;
    sum_z2 += z * z;
  }
  EXPECT_NEAR(sum / kN, 30.0, 0.3);  // sd of the mean: 30 / sqrt(200000) ~ 0.07
  EXPECT_NEAR(sum_z / kN, 0.0, 0.01);
  EXPECT_NEAR(sum_z2 / kN, 1.0, 0.02);
}

TEST(RngDistributions, TheSameSeedGivesTheSameDraws) {
  Rng a(42, StreamPurpose::Test), b(42, StreamPurpose::Test);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.exponential(2.0), b.exponential(2.0));
    EXPECT_EQ(a.standard_normal(), b.standard_normal());
  }
}

}  // namespace
}  // namespace afada
