// Channel: latency (fixed plus jitter), loss, duplication, the delivery callback's
// verdict, per-kind counts and bytes, and seeded reproducibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/channel.hpp"
#include "core/event_queue.hpp"

namespace afada {
namespace {

ChannelParams params(double latency, double jitter, double loss, double duplication) {
  ChannelParams p;
  p.latency_s = latency;
  p.latency_jitter_s = jitter;
  p.loss = loss;
  p.duplication = duplication;
  return p;
}

// |observed - n p| within `k` binomial standard deviations.
void expect_binomial(std::uint64_t observed, std::uint64_t n, double p, double k = 5.0) {
  const double mean = static_cast<double>(n) * p;
  const double sd = std::sqrt(static_cast<double>(n) * p * (1.0 - p));
  EXPECT_LE(std::abs(static_cast<double>(observed) - mean), k * sd)
      << "observed " << observed << " of " << n << ", expected about " << mean << " (sd " << sd << ")";
}

// Sends `n` messages at time 0 and returns, in delivery order, (message index, time).
std::vector<std::pair<int, std::int64_t>> delivery_trace(const ChannelParams& p, std::uint64_t seed, int n) {
  EventQueue q;
  Channel c(q, p, seed);
  std::vector<std::pair<int, std::int64_t>> trace;
  for (int i = 0; i < n; ++i) {
    c.send(MessageKind::RoutingTable, 8, [&trace, &q, i] {
      trace.emplace_back(i, q.now().count());
      return true;
    });
  }
  q.run_until(SimTime{10'000'000});
  return trace;
}

// How many copies of each of `n` messages arrived.
std::vector<int> copies(const ChannelParams& p, std::uint64_t seed, int n) {
  std::vector<int> out(static_cast<std::size_t>(n), 0);
  for (const auto& [i, t] : delivery_trace(p, seed, n)) ++out[static_cast<std::size_t>(i)];
  return out;
}

TEST(Channel, KindNames) {
  EXPECT_EQ(message_kind_name(MessageKind::Heartbeat), "heartbeat");
  EXPECT_EQ(message_kind_name(MessageKind::RoutingTable), "routing_table");
}

TEST(Channel, DefaultParams) {
  const ChannelParams p;
  EXPECT_DOUBLE_EQ(p.latency_s, 0.005);
  EXPECT_DOUBLE_EQ(p.latency_jitter_s, 0.0);
  EXPECT_DOUBLE_EQ(p.loss, 0.0);
  EXPECT_DOUBLE_EQ(p.duplication, 0.0);
}

TEST(Channel, FixedLatencyDeliversAtExactlyNowPlusLatency) {
  EventQueue q;
  Channel c(q, params(0.005, 0.0, 0.0, 0.0), 1);
  EXPECT_DOUBLE_EQ(c.params().latency_s, 0.005);
  q.run_until(SimTime{1000});
  std::vector<std::int64_t> at;
  c.send(MessageKind::Heartbeat, 4, [&] {
    at.push_back(q.now().count());
    return true;
  });
  EXPECT_EQ(q.pending(), 1U);
  EXPECT_EQ(q.next_time(SimTime{0}), SimTime{6000});
  // Nothing is delivered before the latency has passed.
  q.run_until(SimTime{5999});
  EXPECT_TRUE(at.empty());
  EXPECT_EQ(c.counts(MessageKind::Heartbeat).delivered, 0U);
  q.run_until(SimTime{6000});
  EXPECT_EQ(at, std::vector<std::int64_t>{6000});
  EXPECT_EQ(c.counts(MessageKind::Heartbeat).delivered, 1U);

  // A later send measures from its own send time.
  q.run_until(SimTime{20'000});
  c.send(MessageKind::Heartbeat, 4, [&] {
    at.push_back(q.now().count());
    return true;
  });
  q.run_until(SimTime{100'000});
  EXPECT_EQ(at, (std::vector<std::int64_t>{6000, 25'000}));
}

TEST(Channel, FixedLatencyKeepsSendOrder) {
  const auto trace = delivery_trace(params(0.0123, 0.0, 0.0, 0.0), 5, 50);
  ASSERT_EQ(trace.size(), 50U);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(trace[static_cast<std::size_t>(i)].first, i);
    EXPECT_EQ(trace[static_cast<std::size_t>(i)].second, 12'300);
  }
}

TEST(Channel, JitterStaysWithinLatencyPlusJitter) {
  const int n = 5000;
  const auto trace = delivery_trace(params(0.002, 0.003, 0.0, 0.0), 77, n);
  ASSERT_EQ(trace.size(), static_cast<std::size_t>(n));
  std::int64_t lo = INT64_MAX;
  std::int64_t hi = INT64_MIN;
  double sum = 0.0;
  bool reordered = false;
  for (std::size_t k = 0; k < trace.size(); ++k) {
    const std::int64_t t = trace[k].second;
    EXPECT_GE(t, 2000);
    EXPECT_LE(t, 5000);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
    sum += static_cast<double>(t);
    if (k > 0 && trace[k].first < trace[k - 1].first) reordered = true;
    if (k > 0) {
      EXPECT_LE(trace[k - 1].second, t);  // the trace is in delivery order
    }
  }
  // The jitter is really used: the spread covers nearly the whole interval,
  // the mean sits in the middle, and messages overtake each other.
  EXPECT_LT(lo, 2050);
  EXPECT_GT(hi, 4950);
  EXPECT_NEAR(sum / n, 3500.0, 60.0);
  EXPECT_TRUE(reordered);
}

TEST(Channel, LossZeroDeliversEverything) {
  EventQueue q;
  Channel c(q, params(0.001, 0.0, 0.0, 0.0), 3);
  int called = 0;
  for (int i = 0; i < 1000; ++i) {
    c.send(MessageKind::RoutingTable, 10, [&] {
      ++called;
      return true;
    });
  }
  q.run_until(SimTime{1'000'000});
  const MessageCounts& k = c.counts(MessageKind::RoutingTable);
  EXPECT_EQ(called, 1000);
  EXPECT_EQ(k.sent, 1000U);
  EXPECT_EQ(k.lost, 0U);
  EXPECT_EQ(k.duplicated, 0U);
  EXPECT_EQ(k.delivered, 1000U);
  EXPECT_EQ(k.undeliverable, 0U);
}

TEST(Channel, LossOneDeliversNothing) {
  EventQueue q;
  Channel c(q, params(0.001, 0.002, 1.0, 0.5), 3);
  int called = 0;
  for (int i = 0; i < 1000; ++i) {
    c.send(MessageKind::Heartbeat, 3, [&] {
      ++called;
      return true;
    });
  }
  EXPECT_EQ(q.pending(), 0U);  // nothing even scheduled
  q.run_until(SimTime{1'000'000});
  const MessageCounts& k = c.counts(MessageKind::Heartbeat);
  EXPECT_EQ(called, 0);
  EXPECT_EQ(k.sent, 1000U);
  EXPECT_EQ(k.lost, 1000U);
  EXPECT_EQ(k.duplicated, 0U);  // a lost message is not duplicated
  EXPECT_EQ(k.delivered, 0U);
  EXPECT_EQ(k.undeliverable, 0U);
  EXPECT_EQ(k.bytes_sent, 3000U);  // bytes count what was sent, lost or not
}

TEST(Channel, LossRateMatchesProbability) {
  const std::uint64_t n = 20'000;
  for (std::uint64_t seed : {1ULL, 2ULL, 12345ULL}) {
    SCOPED_TRACE(seed);
    EventQueue q;
    Channel c(q, params(0.001, 0.0, 0.3, 0.0), seed);
    std::uint64_t called = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      c.send(MessageKind::RoutingTable, 1, [&] {
        ++called;
        return true;
      });
    }
    q.run_until(SimTime{1'000'000});
    const MessageCounts& k = c.counts(MessageKind::RoutingTable);
    EXPECT_EQ(k.sent, n);
    expect_binomial(k.lost, n, 0.3);
    EXPECT_GT(k.lost, 0U);
    EXPECT_EQ(k.delivered, n - k.lost);
    EXPECT_EQ(called, k.delivered);
    EXPECT_EQ(k.duplicated, 0U);
  }
}

TEST(Channel, DuplicationRateMatchesProbability) {
  const std::uint64_t n = 20'000;
  EventQueue q;
  Channel c(q, params(0.001, 0.0, 0.0, 0.25), 99);
  std::uint64_t called = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    c.send(MessageKind::Heartbeat, 1, [&] {
      ++called;
      return true;
    });
  }
  q.run_until(SimTime{1'000'000});
  const MessageCounts& k = c.counts(MessageKind::Heartbeat);
  expect_binomial(k.duplicated, n, 0.25);
  EXPECT_EQ(k.lost, 0U);
  EXPECT_EQ(k.delivered, n + k.duplicated);
  EXPECT_EQ(called, k.delivered);
}

TEST(Channel, DuplicatesAreTwoCopiesOfOneMessage) {
  const auto per_message = copies(params(0.001, 0.001, 0.0, 0.5), 4, 2000);
  int twice = 0;
  for (int c : per_message) {
    EXPECT_TRUE(c == 1 || c == 2) << c;
    twice += c == 2 ? 1 : 0;
  }
  expect_binomial(static_cast<std::uint64_t>(twice), 2000, 0.5);
}

TEST(Channel, LossAndDuplicationTogether) {
  const std::uint64_t n = 20'000;
  EventQueue q;
  Channel c(q, params(0.001, 0.0005, 0.2, 0.1), 8);
  for (std::uint64_t i = 0; i < n; ++i) c.send(MessageKind::RoutingTable, 2, [] { return true; });
  q.run_until(SimTime{1'000'000});
  const MessageCounts& k = c.counts(MessageKind::RoutingTable);
  expect_binomial(k.lost, n, 0.2);
  // Only messages that survive can be duplicated.
  expect_binomial(k.duplicated, n, 0.8 * 0.1);
  EXPECT_EQ(k.delivered, n - k.lost + k.duplicated);
}

TEST(Channel, FalseFromDeliverCountsAsUndeliverable) {
  EventQueue q;
  Channel c(q, params(0.001, 0.0, 0.0, 0.0), 1);
  bool receiver_alive = true;
  for (int i = 0; i < 10; ++i) {
    c.send(MessageKind::RoutingTable, 5, [&] { return receiver_alive; });
  }
  q.run_until(SimTime{500});  // not yet arrived
  receiver_alive = false;     // the receiver is removed while the messages fly
  q.run_until(SimTime{2000});
  const MessageCounts& k = c.counts(MessageKind::RoutingTable);
  EXPECT_EQ(k.sent, 10U);
  EXPECT_EQ(k.delivered, 0U);
  EXPECT_EQ(k.undeliverable, 10U);

  int n = 0;
  for (int i = 0; i < 6; ++i) c.send(MessageKind::RoutingTable, 5, [&n] { return ++n % 2 == 0; });
  q.run_until(SimTime{10'000});
  EXPECT_EQ(k.delivered, 3U);
  EXPECT_EQ(k.undeliverable, 13U);
  EXPECT_EQ(k.lost, 0U);
}

TEST(Channel, CountsAreKeptPerKindAndTotalAddsThem) {
  EventQueue q;
  Channel c(q, params(0.001, 0.0, 0.0, 0.0), 1);
  for (int i = 0; i < 3; ++i) c.send(MessageKind::Heartbeat, 10, [] { return true; });
  c.send(MessageKind::RoutingTable, 100, [] { return true; });
  c.send(MessageKind::RoutingTable, 250, [] { return false; });
  // Sending is counted at once, delivery on arrival.
  EXPECT_EQ(c.counts(MessageKind::Heartbeat).sent, 3U);
  EXPECT_EQ(c.counts(MessageKind::Heartbeat).delivered, 0U);
  q.run_until(SimTime{10'000});

  const MessageCounts& hb = c.counts(MessageKind::Heartbeat);
  const MessageCounts& rt = c.counts(MessageKind::RoutingTable);
  EXPECT_EQ(hb.sent, 3U);
  EXPECT_EQ(hb.bytes_sent, 30U);
  EXPECT_EQ(hb.delivered, 3U);
  EXPECT_EQ(hb.undeliverable, 0U);
  EXPECT_EQ(rt.sent, 2U);
  EXPECT_EQ(rt.bytes_sent, 350U);
  EXPECT_EQ(rt.delivered, 1U);
  EXPECT_EQ(rt.undeliverable, 1U);

  const MessageCounts t = c.total();
  EXPECT_EQ(t.sent, 5U);
  EXPECT_EQ(t.bytes_sent, 380U);
  EXPECT_EQ(t.delivered, 4U);
  EXPECT_EQ(t.undeliverable, 1U);
  EXPECT_EQ(t.lost, 0U);
  EXPECT_EQ(t.duplicated, 0U);
}

TEST(Channel, TotalAddsLostAndDuplicatedToo) {
  EventQueue q;
  Channel c(q, params(0.001, 0.0, 0.3, 0.3), 21);
  for (int i = 0; i < 500; ++i) {
    c.send(i % 2 == 0 ? MessageKind::Heartbeat : MessageKind::RoutingTable, 7, [] { return true; });
  }
  q.run_until(SimTime{10'000});
  const MessageCounts& hb = c.counts(MessageKind::Heartbeat);
  const MessageCounts& rt = c.counts(MessageKind::RoutingTable);
  const MessageCounts t = c.total();
  EXPECT_EQ(hb.sent, 250U);
  EXPECT_EQ(rt.sent, 250U);
  EXPECT_GT(hb.lost, 0U);
  EXPECT_GT(rt.duplicated, 0U);
  EXPECT_EQ(t.sent, hb.sent + rt.sent);
  EXPECT_EQ(t.lost, hb.lost + rt.lost);
  EXPECT_EQ(t.duplicated, hb.duplicated + rt.duplicated);
  EXPECT_EQ(t.delivered, hb.delivered + rt.delivered);
  EXPECT_EQ(t.bytes_sent, 3500U);
}

TEST(Channel, SameSeedSameSequenceDifferentSeedDifferent) {
  const ChannelParams p = params(0.001, 0.004, 0.1, 0.1);
  const auto a = delivery_trace(p, 42, 1000);
  const auto b = delivery_trace(p, 42, 1000);
  const auto other = delivery_trace(p, 43, 1000);
  ASSERT_GT(a.size(), 800U);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  // Not merely a shift: many individual delivery times differ.
  std::vector<std::int64_t> ta;
  std::vector<std::int64_t> to;
  for (const auto& e : a) ta.push_back(e.second);
  for (const auto& e : other) to.push_back(e.second);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < std::min(ta.size(), to.size()); ++i) differ += ta[i] != to[i] ? 1U : 0U;
  EXPECT_GT(differ, 100U);
}

TEST(Channel, SameSeedSameLossPattern) {
  const ChannelParams p = params(0.001, 0.0, 0.5, 0.0);
  EXPECT_EQ(copies(p, 7, 2000), copies(p, 7, 2000));
  EXPECT_NE(copies(p, 7, 2000), copies(p, 8, 2000));
}

// channel.cpp says loss and duplication are drawn for every message "so the stream's
// use does not depend on earlier outcomes beyond the message count". Then whether
// message i is lost depends only on the seed and i, not on whether earlier messages
// were duplicated: changing the duplication probability (keeping it > 0) must not
// change which messages are lost.
TEST(Channel, LossPatternDoesNotDependOnEarlierDuplicationOutcomes) {
  const auto lost = [](const std::vector<int>& c) {
    std::vector<bool> out;
    for (int k : c) out.push_back(k == 0);
    return out;
  };
  const auto a = lost(copies(params(0.001, 0.002, 0.3, 0.2), 7, 2000));
  const auto b = lost(copies(params(0.001, 0.002, 0.3, 0.4), 7, 2000));
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace afada
