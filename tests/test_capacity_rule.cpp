// The capacity rule of a parking study on synthetic rows (parking/capacity_rule.hpp),
// the rates option, the plan and runs.csv read back to the same bytes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/input_error.hpp"
#include "core/rng.hpp"
#include "parking/capacity_rule.hpp"
#include "parking/capacity_table.hpp"

namespace afada::parking {
namespace {

// A queue sampled every minute for an hour: `at(t_s)` vehicles.
template <typename F>
std::vector<QueueSample> minutes(F at) {
  std::vector<QueueSample> q;
  for (int k = 0; k <= 60; ++k) q.push_back({60.0 * k, at(60.0 * k)});
  return q;
}

TEST(CapacityRule, AQueueThatKeepsGrowingIsCaught) {
  // Demand 300/h, served 240/h: 60 more vehicles outside every hour.
  const auto q = minutes([](double t) { return std::floor(60.0 * t / 3600.0); });
  const QueueVerdict v = judge_queue(q, 3600.0, 300.0, CapacityRule{});
  EXPECT_TRUE(v.growing);
  EXPECT_NEAR(v.slope_per_h, 60.0, 3.0);
  EXPECT_EQ(v.max, 60.0);
  EXPECT_EQ(v.end, 60.0);
}

// The queue of a single server with Poisson arrivals (rate_per_h) and exponential
// services (serve_per_h), sampled every minute for an hour.
std::vector<QueueSample> birth_death(double rate_per_h, double serve_per_h, std::uint64_t seed) {
  Rng rng(seed, StreamPurpose::Scenario);
  const auto draw = [&rng](double per_h) { return -std::log(1.0 - rng.uniform01()) * 3600.0 / per_h; };
  std::vector<QueueSample> q;
  double t = 0.0, queued = 0.0;
  double next_arrival = draw(rate_per_h), next_service = draw(serve_per_h);
  for (int k = 0; k <= 60; ++k) {
    const double sample_s = 60.0 * k;
    while (std::min(next_arrival, next_service) <= sample_s) {
      if (next_arrival <= next_service) {
        t = next_arrival;
        queued += 1.0;
        next_arrival = t + draw(rate_per_h);
      } else {
        t = next_service;
        if (queued > 0) queued -= 1.0;
        next_service = t + draw(serve_per_h);
      }
    }
    q.push_back({sample_s, queued});
  }
  return q;
}

TEST(CapacityRule, ABoundedQueueIsNot) {
  // Served faster than demand (load 0.6), over many seeds.
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    EXPECT_FALSE(judge_queue(birth_death(300.0, 500.0, seed), 3600.0, 300.0, CapacityRule{}).growing) << seed;
  }
  // Up and down by up to 8 vehicles from one minute to the next.
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    Rng rng(seed, StreamPurpose::Scenario);
    const auto q = minutes([&rng](double) { return std::floor(rng.uniform(0.0, 8.0)); });
    EXPECT_FALSE(judge_queue(q, 3600.0, 300.0, CapacityRule{}).growing) << seed;
  }
  // A queue that filled early and then stays put, under a tenth of the arrivals.
  const auto plateau = minutes([](double t) { return std::min(t / 60.0, 20.0); });
  EXPECT_FALSE(judge_queue(plateau, 3600.0, 300.0, CapacityRule{}).growing);
}

TEST(CapacityRule, ABacklogCountsEvenWhenFlat) {
  // 40 vehicles outside for the last half hour of 300 arrivals: no slope, but a backlog.
  const auto q = minutes([](double t) { return std::min(t / 45.0, 40.0); });
  const QueueVerdict v = judge_queue(q, 3600.0, 300.0, CapacityRule{});
  EXPECT_NEAR(v.slope_per_h, 0.0, 1e-9);
  EXPECT_TRUE(v.growing);
}

TEST(CapacityRule, AnOverloadedServerIsCaught) {
  // Load 1.3: the queue gains 90 vehicles an hour on average.
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    EXPECT_TRUE(judge_queue(birth_death(390.0, 300.0, seed), 3600.0, 390.0, CapacityRule{}).growing) << seed;
  }
}

TEST(CapacityRule, ASmallRiseAtTheEndIsNoBacklog) {
  // Zero until the last quarter, then one car: steep, but under min_queue.
  const auto q = minutes([](double t) { return t >= 3300 ? 1.0 : 0.0; });
  const QueueVerdict v = judge_queue(q, 3600.0, 60.0, CapacityRule{});
  EXPECT_GT(v.slope_per_h, 0.05 * 60.0);
  EXPECT_FALSE(v.growing);
  CapacityRule strict;
  strict.min_queue = 0.1;
  strict.min_queue_share = 0.0;
  EXPECT_TRUE(judge_queue(q, 3600.0, 60.0, strict).growing);
}

TEST(CapacityRule, OnlyTheWindowCounts) {
  // After the window the queue explodes; inside it, it is flat.
  const auto q = minutes([](double t) { return t <= 1800 ? 1.0 : t; });
  const QueueVerdict v = judge_queue(q, 1800.0, 100.0, CapacityRule{});
  EXPECT_FALSE(v.growing);
  EXPECT_EQ(v.max, 1.0);
}

TEST(CapacityRule, SlopeOfALineAndOfNoSpread) {
  EXPECT_NEAR(least_squares_slope({0, 1, 2, 3}, {1, 3, 5, 7}), 2.0, 1e-12);
  EXPECT_EQ(least_squares_slope({1, 1}, {0, 5}), 0.0);
  EXPECT_EQ(least_squares_slope({1}, {5}), 0.0);
}

TEST(CapacityRule, TheCapacityIsTheLastRateBoundedEverywhereBelow) {
  std::vector<RunVerdict> runs;
  for (double rate : {100.0, 200.0, 300.0, 400.0}) {
    for (int seed = 0; seed < 3; ++seed) runs.push_back({rate, false, false});
  }
  runs[7].growing = true;  // one seed at 300/h
  runs[11].gridlocked = true;
  CapacityDecision d = decide_capacity(runs);
  ASSERT_TRUE(d.capacity_per_h);
  EXPECT_EQ(*d.capacity_per_h, 200.0);
  EXPECT_EQ(*d.first_unbounded_per_h, 300.0);
  EXPECT_NE(d.decided.find("1 of 3"), std::string::npos) << d.decided;
  // A bounded rate above a failing one does not count.
  runs[7].growing = false;
  d = decide_capacity(runs);
  EXPECT_EQ(*d.capacity_per_h, 300.0);
  EXPECT_EQ(*d.first_unbounded_per_h, 400.0);
  // Nothing fails: at least the highest rate.
  runs[11].gridlocked = false;
  d = decide_capacity(runs);
  EXPECT_EQ(*d.capacity_per_h, 400.0);
  EXPECT_FALSE(d.first_unbounded_per_h);
  EXPECT_NE(d.decided.find("at least"), std::string::npos);
  // The lowest already fails: below the range.
  runs[0].gridlocked = true;
  d = decide_capacity(runs);
  EXPECT_FALSE(d.capacity_per_h);
  EXPECT_EQ(*d.first_unbounded_per_h, 100.0);
}

TEST(CapacityRates, RangesAndErrors) {
  EXPECT_EQ(parse_rates("100:400:100", "--rates"), (std::vector<double>{100, 200, 300, 400}));
  EXPECT_EQ(parse_rates("100:450:100", "--rates"), (std::vector<double>{100, 200, 300, 400}));
  EXPECT_EQ(parse_rates("0.1:0.3:0.1", "--rates"), (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_EQ(parse_rates("250", "--rates"), (std::vector<double>{250}));
  for (const char* bad : {"", "a:b:c", "100:50:10", "0:100:10", "100:200:0", "100:200", "1:1e6:1", "100:200:-5"}) {
    EXPECT_THROW(parse_rates(bad, "--rates"), InputError) << bad;
  }
}

CapacityParams small_study() {
  CapacityParams p;
  p.lots = {"a.map", "b.map"};
  p.rates_per_h = {100, 200};
  p.seeds = 3;
  p.first_seed = 7;
  p.methods = {CapacityMethod::Afada, CapacityMethod::Native};
  return p;
}

TEST(CapacityPlan, OrderSeedsAndShards) {
  const CapacityParams p = small_study();
  const auto plan = plan_capacity_runs(p);
  ASSERT_EQ(plan.size(), 2U * 2U * 3U * 2U);
  for (std::size_t i = 0; i < plan.size(); ++i) EXPECT_EQ(plan[i].index, i);
  EXPECT_EQ(plan[0].method, CapacityMethod::Afada);
  EXPECT_EQ(plan[1].method, CapacityMethod::Native);
  EXPECT_EQ(plan[1].seed, plan[0].seed);  // both methods face the same arrivals
  EXPECT_EQ(plan[2].seed, 8U);
  EXPECT_EQ(plan[6].rate_per_h, 200.0);
  EXPECT_EQ(plan[12].lot, 1U);
  EXPECT_EQ(plan[12].seed, 7U);  // every rate and lot has the same seeds
}

TEST(CapacityTable, RunsCsvReadsBackToTheSameBytes) {
  const CapacityParams p = small_study();
  std::vector<CapacityRow> rows;
  for (const CapacityRunSpec& t : plan_capacity_runs(p)) {
    CapacityRow r;
    r.spec = t;
    r.arrivals = 90 + t.index;
    r.served_in_window = 80;
    r.served_per_h = 80.0 / 3.0;
    r.entered_per_h = 1e-7 * static_cast<double>(t.index);
    r.queue_mean = 0.1 * static_cast<double>(t.index);
    r.queue_max = 4;
    r.queue_slope_per_h = -1.0 / 7.0;
    r.growing = t.index % 5 == 0;
    if (t.index % 3 != 0) r.search_mean_s = 12.345678901234567;
    if (t.method == CapacityMethod::Native) {
      r.teleports = t.index % 2;
    } else {
      r.knots = 1;
      r.open_knots = 0;
      r.stuck = 2;
    }
    r.gridlocked = t.index % 4 == 0;
    r.wall_s = 1.5;
    rows.push_back(r);
  }
  const std::string csv = runs_csv(rows, p);
  EXPECT_EQ(runs_csv(parse_runs_csv(csv, "runs.csv", p), p), csv);
  const std::string with_wall = runs_csv(rows, p, true);
  const auto back = parse_runs_csv(with_wall, "rows", p);
  EXPECT_EQ(back[3].wall_s, 1.5);
  EXPECT_EQ(runs_csv(back, p), csv);
  // A row that is not the plan's is refused with its line.
  std::string wrong = csv;
  wrong.replace(wrong.find("\n2,a.map,100,2,8,afada"), 22, "\n2,a.map,100,2,9,afada");
  try {
    parse_runs_csv(wrong, "runs.csv", p);
    FAIL() << "a row with another seed was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runs.csv:4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_runs_csv("index,lot\n", "runs.csv", p), InputError);
}

}  // namespace
}  // namespace afada::parking
