// RoutingTable against a literal transcription of the paper's Algorithm 1 (std::map
// tables, clear and rebuild every round): the optimised layout must give exactly the
// same dist and next, whatever the sequence of inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>

#include "cells/routing_table.hpp"

namespace afada {
namespace {

using LiteralTable = std::map<std::uint32_t, std::uint16_t>;

// Algorithm 1, lines 3-8, as printed: neighbours visited in port order.
std::pair<LiteralTable, std::map<std::uint32_t, std::uint8_t>> literal_round(
    std::uint32_t self, std::uint16_t D, const std::array<std::optional<LiteralTable>, 4>& neighbours) {
  LiteralTable dist;
  std::map<std::uint32_t, std::uint8_t> next;
  dist[self] = 0;
  next[self] = kNextSelf;
  for (std::uint8_t j = 0; j < 4; ++j) {
    if (!neighbours[j]) continue;
    for (const auto& [k, v] : *neighbours[j]) {
      if (v >= D) continue;
      if (dist.find(k) == dist.end() || v + 1 < dist[k]) {
        dist[k] = static_cast<std::uint16_t>(v + 1);
        next[k] = j;
      }
    }
  }
  return {dist, next};
}

LiteralTable to_literal(const RouteSnapshot& s) {
  LiteralTable t;
  for (std::uint32_t k = 0; k < s.words.size(); ++k) {
    if (word_dist(s.words[k]) != kNoRoute) t[k] = word_dist(s.words[k]);
  }
  return t;
}

// A neighbour's table as received: only its dist bits matter to the receiver, so
// the next bits are filled with noise to prove it.
RouteWord word(std::uint16_t dist, std::uint64_t noise = 7) {
  return dist == kNoRoute ? kAbsentWord : static_cast<RouteWord>(dist << 3U | (noise % 8));
}

SnapshotPtr snapshot(TableWorkspace& v, const std::vector<std::uint16_t>& dist) {
  auto s = SnapshotBuffer(new RouteSnapshot());
  s->version = v.take_version();
  for (std::size_t k = 0; k < dist.size(); ++k) s->words.push_back(word(dist[k], k));
  for (auto d : dist) s->present += d != kNoRoute;
  return s;
}

TEST(RoutingTable, FirstRoundWithoutNeighboursKnowsOnlyItself) {
  TableWorkspace v;
  RoutingTable t(CellId{2}, 5, 10, v);
  EXPECT_EQ(t.published()->present, 0U);
  EXPECT_TRUE(t.recompute({}));
  EXPECT_EQ(t.dist(CellId{2}), 0);
  EXPECT_EQ(t.next(CellId{2}), kNextSelf);
  EXPECT_EQ(t.dist(CellId{0}), kNoRoute);
  EXPECT_EQ(t.next(CellId{0}), kNextNone);
  EXPECT_EQ(t.published()->present, 1U);
}

TEST(RoutingTable, AddsOneHopAndIgnoresEntriesAtOrAboveD) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 6, 5, v);
  PortInputs in{};
  in[index(Direction::East)] = snapshot(v, {1, 0, 3, 4, 5, kNoRoute});
  t.recompute(in);
  EXPECT_EQ(t.dist(CellId{0}), 0);  // itself, not 1 + 1
  EXPECT_EQ(t.dist(CellId{1}), 1);
  EXPECT_EQ(t.next(CellId{1}), index(Direction::East));
  EXPECT_EQ(t.dist(CellId{2}), 4);
  EXPECT_EQ(t.dist(CellId{3}), 5);         // 4 < D = 5: kept, as D itself
  EXPECT_EQ(t.dist(CellId{4}), kNoRoute);  // 5 >= D: ignored
  EXPECT_EQ(t.dist(CellId{5}), kNoRoute);
}

TEST(RoutingTable, TiesGoToTheFirstPortAndStrictlyShorterWins) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 3, 10, v);
  PortInputs in{};
  in[index(Direction::South)] = snapshot(v, {kNoRoute, 2, 1});
  in[index(Direction::North)] = snapshot(v, {kNoRoute, 2, 3});
  t.recompute(in);
  EXPECT_EQ(t.dist(CellId{1}), 3);
  EXPECT_EQ(t.next(CellId{1}), index(Direction::North));  // tie: North comes first
  EXPECT_EQ(t.dist(CellId{2}), 2);
  EXPECT_EQ(t.next(CellId{2}), index(Direction::South));  // strictly shorter
}

TEST(RoutingTable, AnUnchangedRoundKeepsTheSameSnapshot) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 4, 10, v);
  PortInputs in{};
  in[1] = snapshot(v, {1, 0, 1, 2});
  ASSERT_TRUE(t.recompute(in));
  const RouteSnapshot* before = t.published().get();
  const auto version = before->version;
  EXPECT_FALSE(t.recompute(in));
  EXPECT_EQ(t.published().get(), before);  // nothing copied, nothing published
  EXPECT_EQ(t.published()->version, version);
}

std::array<const RouteSnapshot*, kPortCount> raw(const PortInputs& p) {
  std::array<const RouteSnapshot*, kPortCount> r{};
  for (std::size_t i = 0; i < kPortCount; ++i) r[i] = p[i].get();
  return r;
}

// recompute() asks same_inputs() first: true exactly when it may return at once.
TEST(RoutingTable, SameInputsIsTrueOnlyForTheSnapshotsOfTheLastRound) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 4, 10, v);
  PortInputs in{};
  in[1] = snapshot(v, {1, 0, 1, 2});
  EXPECT_FALSE(t.same_inputs(raw(in)));  // nothing computed yet
  ASSERT_TRUE(t.recompute(in));
  EXPECT_TRUE(t.same_inputs(raw(in)));
  PortInputs other = in;
  other[1] = snapshot(v, {1, 0, 1, 2});  // the same table, another snapshot
  EXPECT_FALSE(t.same_inputs(raw(other)));
  other = in;
  other[2] = in[1];  // another port
  EXPECT_FALSE(t.same_inputs(raw(other)));
  Rng rng(1, StreamPurpose::CorruptState);
  t.corrupt(rng);  // a table not derived from its inputs
  EXPECT_FALSE(t.same_inputs(raw(in)));
}

// A table keeps no reference to its inputs (only messages and the cells' copies
// do), so their owner may rewrite a buffer once those are gone; the table tells the
// new content from the old by its version, at the same address.
TEST(RoutingTable, HoldsNoInputAndTellsAReusedBufferByItsVersion) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 4, 10, v);
  SnapshotBuffer n(new RouteSnapshot());
  n->version = v.take_version();
  n->words = {word(1), word(0), word(1), word(2)};
  n->present = 4;
  PortInputs in{};
  in[1] = n;
  ASSERT_TRUE(t.recompute(in));
  in = {};
  EXPECT_EQ(n->use_count(), 1U);  // only the owner's buffer is left
  n->version = v.take_version();  // rewritten, as its owner may now: key 3 is farther
  n->words[3] = word(5);
  in[1] = n;
  EXPECT_FALSE(t.same_inputs(raw(in)));  // the same address, another version
  EXPECT_TRUE(t.recompute(in));
  EXPECT_EQ(t.dist(CellId{3}), 6);
  EXPECT_EQ(t.next(CellId{3}), 1);
  EXPECT_EQ(n->use_count(), 2U);  // the owner's and `in`: still none of the table's
  // Rewritten once more as a diff on the version the table used, as an owner
  // replays it: the incremental recompute takes the diff.
  in = {};
  const std::uint64_t used = n->version;
  n->version = v.take_version();
  n->base_version = used;
  n->diff_valid = true;
  n->changes = {{3, word(5), word(1)}};
  n->words[3] = word(1);
  in[1] = n;
  EXPECT_TRUE(t.recompute(in));
  EXPECT_EQ(t.dist(CellId{3}), 2);
  EXPECT_EQ(t.next(CellId{3}), 1);
}

TEST(RoutingTable, ANeighbourThatLeavesTakesItsRoutesAlong) {
  TableWorkspace v;
  RoutingTable t(CellId{0}, 3, 10, v);
  PortInputs in{};
  in[0] = snapshot(v, {1, 0, kNoRoute});
  in[2] = snapshot(v, {1, kNoRoute, 0});
  t.recompute(in);
  EXPECT_EQ(t.dist(CellId{2}), 1);
  in[2] = nullptr;  // "clear" of line 3: nothing survives without a neighbour
  t.recompute(in);
  EXPECT_EQ(t.dist(CellId{2}), kNoRoute);
  EXPECT_EQ(t.next(CellId{2}), kNextNone);
  EXPECT_EQ(t.dist(CellId{1}), 1);
}

TEST(RoutingTable, CorruptStateIsReplacedByTheExactResultOfOneRound) {
  TableWorkspace v;
  Rng rng(7);
  RoutingTable t(CellId{1}, 50, 20, v);
  t.corrupt(rng);
  EXPECT_GT(t.published()->present, 0U);
  PortInputs in{};
  in[3] = RoutingTable::garbage_snapshot(50, 20, v, rng);
  t.recompute(in);
  const auto [want, want_next] = literal_round(1, 20, {std::nullopt, std::nullopt, std::nullopt, to_literal(*in[3])});
  EXPECT_EQ(to_literal(*t.published()), want);
  for (const auto& [k, p] : want_next) EXPECT_EQ(t.next(CellId{k}), p) << "key " << k;
}

// The main property: over random sequences of inputs (changes published with and
// without diffs, ports appearing and disappearing, garbage, keys at and above D),
// every recompute equals the literal algorithm on the same inputs.
TEST(RoutingTable, IncrementalRecomputeEqualsLiteralAlgorithmOnRandomInputs) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed, StreamPurpose::Test);
    const auto n = static_cast<std::uint32_t>(8 + rng.below(120));
    const auto D = static_cast<std::uint16_t>(3 + rng.below(30));
    const auto self = static_cast<std::uint32_t>(rng.below(n));
    TableWorkspace v;
    RoutingTable t(CellId{self}, n, D, v);
    PortInputs in{};
    for (int round = 0; round < 60; ++round) {
      for (std::size_t p = 0; p < 4; ++p) {
        const auto what = rng.below(10);
        if (what == 0) {
          in[p] = nullptr;
        } else if (what <= 3 || !in[p]) {
          // A neighbour's next table: a few keys changed, described by a diff.
          auto s = SnapshotBuffer(new RouteSnapshot());
          s->version = v.take_version();
          if (in[p]) {
            s->words = in[p]->words;
          } else {
            s->words.assign(n, kAbsentWord);
          }
          const auto changes = rng.below(6);
          for (std::uint64_t c = 0; c < changes; ++c) {
            const auto k = static_cast<std::uint32_t>(rng.below(n));
            const RouteWord val =
                rng.below(4) == 0 ? kAbsentWord : word(static_cast<std::uint16_t>(rng.below(D + 3ULL)), rng.below(8));
            if (s->words[k] == val) continue;
            const RouteWord before = in[p] ? in[p]->words[k] : kAbsentWord;
            // A key may change twice in one snapshot: the diff keeps one entry per key.
            auto it =
                std::find_if(s->changes.begin(), s->changes.end(), [&](const RouteChange& x) { return x.key == k; });
            if (it == s->changes.end()) {
              s->changes.push_back({k, before, val});
            } else {
              it->after = val;
            }
            s->words[k] = val;
          }
          if (in[p] && rng.below(3) != 0) {
            s->base_version = in[p]->version;
            s->diff_valid = true;
          }
          for (auto w : s->words) s->present += w != kAbsentWord;
          in[p] = s;
        } else if (what == 4) {
          in[p] = RoutingTable::garbage_snapshot(n, D, v, rng);
        }  // else: unchanged
      }
      t.recompute(in);
      std::array<std::optional<LiteralTable>, 4> lit;
      for (std::size_t p = 0; p < 4; ++p) {
        if (in[p]) lit[p] = to_literal(*in[p]);
      }
      const auto [want, want_next] = literal_round(self, D, lit);
      ASSERT_EQ(to_literal(*t.published()), want) << "seed " << seed << " round " << round;
      for (std::uint32_t k = 0; k < n; ++k) {
        const auto it = want_next.find(k);
        ASSERT_EQ(t.next(CellId{k}), it == want_next.end() ? kNextNone : it->second)
            << "seed " << seed << " round " << round << " key " << k;
      }
      ASSERT_EQ(t.published()->present, want.size());
    }
  }
}

TEST(RoutingTable, RejectsImpossibleParameters) {
  TableWorkspace v;
  EXPECT_THROW(RoutingTable(CellId{5}, 5, 10, v), std::invalid_argument);
  EXPECT_THROW(RoutingTable(CellId{0}, 5, 0, v), std::invalid_argument);
}

}  // namespace
}  // namespace afada
