// Parking search by the cells: vehicles that know no map find vacant
// bays, greedily as the paper's demo does or down the cells' distance to the
// nearest vacant bay; the distance field is checked against an independent BFS.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "core/input_error.hpp"
#include "parking/parking_report.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"

namespace afada {
namespace {

std::string demo(const std::string& search, int vehicles) {
  // The priority rule, without booking: vehicles come in and search.
  std::string y = "map: demo-4x4.map\nseed: 3\nduration_s: 900\nprotocol: {tie_break: priority}\nvehicles:\n";
  for (int i = 0; i < vehicles; ++i) {
    y += "  - {start: [1, 3], enter_s: " + std::to_string(6 * i + 1) + ", park: " + search +
         ", dwell_s: " + std::to_string(60 + 10 * i) + ", destinations: [[2, 3]], order: one, leave: true}\n";
  }
  return y;
}

class ParkingSearch : public testing::TestWithParam<const char*> {};

TEST_P(ParkingSearch, EveryVehicleParksInADistinctBayOrLeavesUnservedWhenTheLotIsFull) {
  const Scenario s = parse_scenario(demo(GetParam(), 10), "park.yaml", AFADA_SOURCE_DIR "/parking");
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  // Bays from the physical truth: where each parked vehicle stood still.
  std::set<Position> bays;
  std::size_t parked = 0;
  for (const VehicleOutcome& o : run.outcomes()) {
    if (!o.bay) continue;
    ++parked;
    EXPECT_EQ(s.map.at(*o.bay).kind, CellKind::Bay) << o.name;
    ASSERT_TRUE(o.parked_s && o.unparked_s);
    EXPECT_GE(*o.unparked_s - *o.parked_s, 60.0 - 1e-9) << o.name;  // it dwelt
    bays.insert(*o.bay);
  }
  // Eight bays and ten vehicles: the first eight park (the stays overlap), the others
  // find the lot full and leave unserved.
  EXPECT_EQ(parked, 8U);
  EXPECT_EQ(bays.size(), 8U);
}

INSTANTIATE_TEST_SUITE_P(Searches, ParkingSearch, testing::Values("greedy", "gradient"));

// With booking (the default rule), the two cars that find the 4x4 demo full wait
// outside, and the first is let in as soon as a car is out: the lot's exit, which
// no move leads back from, tells the bay through its neighbours.
TEST(ParkingBooking, ABayIsLetAgainAsSoonAsItsCarIsOut) {
  std::string y = "map: demo-4x4.map\nseed: 3\nduration_s: 900\nvehicles:\n";
  for (int i = 0; i < 10; ++i) {
    y += "  - {start: [1, 3], enter_s: " + std::to_string(6 * i + 1) +
         ", park: gradient, dwell_s: 60, destinations: [[2, 3]], order: one, leave: true}\n";
  }
  const Scenario s = parse_scenario(y, "park.yaml", AFADA_SOURCE_DIR "/parking");
  ASSERT_TRUE(s.network.reservation.book_bays);
  TrafficRun run(s);
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  std::vector<double> entered, left;
  for (const MoveRecord& m : run.moves()) {
    if (!m.from) entered.push_back(m.t_arrive_s);
    if (!m.to) left.push_back(m.t_arrive_s);
  }
  std::sort(entered.begin(), entered.end());
  std::sort(left.begin(), left.end());
  ASSERT_EQ(entered.size(), 10U);
  ASSERT_EQ(left.size(), 10U);
  EXPECT_LT(entered[8], left[0] + 10.0);  // the ninth car: soon after the first left
  EXPECT_GT(entered[8], left[0]);         // and not before: eight bays
}

// The cells' distance to the nearest vacant bay equals a BFS over the moves the
// map allows, through non-bay cells, from the bays nobody stands on or is promised.
TEST(ParkingSearch, BayDistanceIsTheBfsDistanceToTheNearestVacantBay) {
  Scenario s = parse_scenario(demo("gradient", 3), "park.yaml", AFADA_SOURCE_DIR "/parking");
  for (VehicleSpec& v : s.vehicles) v.dwell_s = 5000;  // they stay parked
  s.duration_s = 120;
  TrafficRun run(s);
  run.run();
  const GridMap& map = s.map;
  const CellNetwork& net = run.network();
  std::set<Position> taken;
  for (const VehicleOutcome& o : run.outcomes()) {
    ASSERT_TRUE(o.bay) << o.name;
    taken.insert(*o.bay);
  }
  // Backwards BFS from the vacant bays over reversed moves, relaying only at non-bays.
  const std::uint16_t none = net.cell(map.id_of({1, 3}))->routing().max_diameter();
  std::vector<int> dist(map.slot_count(), -1);
  std::deque<Position> frontier;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (map.has_cell(p) && map.at(p).kind == CellKind::Bay && taken.count(p) == 0) {
        dist[map.id_of(p).value] = 0;
        frontier.push_back(p);
      }
    }
  }
  while (!frontier.empty()) {
    const Position q = frontier.front();
    frontier.pop_front();
    if (dist[map.id_of(q).value] > 0 && map.at(q).kind == CellKind::Bay) continue;
    for (Direction d : kDirections) {
      const Position p = step(q, d);  // p -> q is the move in direction opposite(d)
      if (!map.inside(p) || !map.has_cell(p) || map.at(p).kind == CellKind::Bay) continue;
      if (!GridMap::move_allowed(map.at(p), map.at(q), opposite(d))) continue;
      if (dist[map.id_of(p).value] >= 0) continue;
      dist[map.id_of(p).value] = dist[map.id_of(q).value] + 1;
      frontier.push_back(p);
    }
  }
  std::size_t checked = 0;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!map.has_cell(p)) continue;
      const int expected = dist[map.id_of(p).value];
      const std::uint16_t got = net.cell(map.id_of(p))->bay_distance();
      if (expected < 0) {
        EXPECT_GE(got, none) << to_string(p);
      } else {
        EXPECT_EQ(got, expected) << to_string(p);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16U);
  EXPECT_EQ(taken.size(), 3U);
}

TEST(ParkingSearch, SelfNavCannotPark) {
  const std::string y = "controller: self_nav\n" + demo("greedy", 1);
  EXPECT_THROW(parse_scenario(y, "park.yaml", AFADA_SOURCE_DIR "/parking"), InputError);
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// What the world's moves say (an entry has no cell to come from, a departure none
// to go to): who entered, who left, and each vehicle's stays in bays, arrival to
// departure (none: still there at the end, or its move out had not arrived; a
// move is listed when it arrives). Vehicles also step into bays on detours, so
// standing in a bay is not yet parking.
struct BayStay {
  Position bay;
  double arrive_s = 0.0;
  std::optional<double> depart_s;
};
struct MovesTally {
  std::set<VehicleId> entered, left;
  std::map<VehicleId, std::vector<BayStay>> bay_stays;
};
MovesTally tally(const std::vector<MoveRecord>& moves, const GridMap& map) {
  MovesTally out;
  for (const MoveRecord& r : moves) {
    if (!r.from) out.entered.insert(r.vehicle);
    if (!r.to) out.left.insert(r.vehicle);
    std::vector<BayStay>& stays = out.bay_stays[r.vehicle];
    if (r.from && map.at(*r.from).kind == CellKind::Bay && !stays.empty()) stays.back().depart_s = r.t_depart_s;
    if (r.to && map.at(*r.to).kind == CellKind::Bay) stays.push_back({*r.to, r.t_arrive_s, {}});
  }
  return out;
}

// The most intervals [from, to) open at once (to missing: open to the end).
std::size_t most_at_once(const std::vector<std::pair<double, std::optional<double>>>& intervals) {
  std::vector<std::pair<double, int>> changes;  // at equal times the end first
  for (const auto& [from, to] : intervals) {
    changes.emplace_back(from, +1);
    if (to) changes.emplace_back(*to, -1);
  }
  std::sort(changes.begin(), changes.end());
  long now = 0, most = 0;
  for (const auto& [time, delta] : changes) most = std::max(most, now += delta);
  return static_cast<std::size_t>(most);
}

// A generated lot with Poisson demand: the vehicles come from the seed alone, the
// run is safe, and its numbers add up: arrivals = served + unserved + queued
// outside + inside at the end; occupancy never above the bays. Each count is also
// taken apart from the report, from the moves the world made (entering, leaving,
// standing in a bay) and from who is in the world at the end.
TEST(ParkingLot, DemandFromTheSeedAndMetricsThatAddUp) {
  const std::string yaml =
      "map: lot-50.map\nduration_s: 1800\nprotocol: {tie_break: priority}\n"
      "parking: {search: gradient, rate_per_h: 900, duration_s: 1800, dwell: 'exp:600'}\n";
  const Scenario a = parse_scenario("seed: 4\n" + yaml, "lot.yaml", AFADA_SOURCE_DIR "/parking");
  const Scenario b = parse_scenario("seed: 4\n" + yaml, "lot.yaml", AFADA_SOURCE_DIR "/parking");
  const Scenario c = parse_scenario("seed: 5\n" + yaml, "lot.yaml", AFADA_SOURCE_DIR "/parking");
  ASSERT_GT(a.vehicles.size(), 30U);
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    EXPECT_EQ(a.vehicles[i].enter_s, b.vehicles[i].enter_s);
    EXPECT_EQ(a.vehicles[i].dwell_s, b.vehicles[i].dwell_s);
    EXPECT_EQ(a.vehicles[i].park, BaySearch::Gradient);
    EXPECT_TRUE(a.vehicles[i].from_outside && a.vehicles[i].leave_at_end);
  }
  EXPECT_TRUE(a.vehicles.size() != c.vehicles.size() || a.vehicles[0].enter_s != c.vehicles[0].enter_s);

  TrafficRun run(a);
  run.run();
  EXPECT_EQ(run.safety().collisions(), 0U);
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  const parking::ParkingTotals t = parking::parking_totals(run);
  EXPECT_EQ(t.arrivals, a.vehicles.size());
  EXPECT_EQ(t.arrivals, t.served + t.unserved + t.queued + t.inside);
  EXPECT_GT(t.served, t.bays);  // the bays are used again and again
  EXPECT_LE(t.peak_occupancy, t.bays);
  EXPECT_EQ(t.bays, 54U);
  const MovesTally moves = tally(run.moves(), a.map);
  EXPECT_EQ(t.entered, moves.entered.size());
  EXPECT_EQ(t.served + t.unserved, moves.left.size());
  // Each vehicle counted as parked stood in its bay from before it was counted
  // parked until it set off again (or the end), by the moves.
  std::size_t parked = 0, left_unparked = 0;
  std::vector<std::pair<double, std::optional<double>>> parked_stays, all_stays;
  const std::vector<VehicleOutcome> outcomes = run.outcomes();
  for (std::uint32_t i = 0; i < outcomes.size(); ++i) {
    const VehicleOutcome& o = outcomes[i];
    const auto it = moves.bay_stays.find(VehicleId{i});
    if (it != moves.bay_stays.end()) {
      for (const BayStay& stay : it->second) all_stays.emplace_back(stay.arrive_s, stay.depart_s);
    }
    if (!o.parked_s) {
      left_unparked += moves.left.count(VehicleId{i});
      continue;
    }
    ++parked;
    ASSERT_TRUE(o.bay) << o.name;
    ASSERT_NE(it, moves.bay_stays.end()) << o.name << " never stood in a bay";
    const auto stay = std::find_if(it->second.begin(), it->second.end(), [&o](const BayStay& st) {
      return st.bay == *o.bay && st.arrive_s <= *o.parked_s && (!st.depart_s || *o.parked_s <= *st.depart_s);
    });
    ASSERT_NE(stay, it->second.end()) << o.name << " was not in its bay when it parked";
    if (stay->depart_s || !o.unparked_s) {
      EXPECT_EQ(stay->depart_s, o.unparked_s) << o.name;
      parked_stays.emplace_back(stay->arrive_s, stay->depart_s);
    } else {  // it set off as the run ended, and that move had not arrived
      EXPECT_GT(*o.unparked_s, run.end_s() - a.network.reservation.timing.move_time_max_s) << o.name;
      parked_stays.emplace_back(stay->arrive_s, o.unparked_s);
    }
  }
  EXPECT_EQ(t.parked, parked);
  EXPECT_EQ(t.unserved, left_unparked);
  EXPECT_LE(t.peak_occupancy, most_at_once(parked_stays));  // counted from parking, not from arriving
  EXPECT_LE(most_at_once(parked_stays), most_at_once(all_stays));
  EXPECT_LE(most_at_once(all_stays), t.bays);
  std::size_t in_world = 0;
  for (std::uint32_t v = 0; v < a.vehicles.size(); ++v) in_world += run.world().pose(VehicleId{v}).has_value();
  EXPECT_EQ(t.inside, in_world);
  // A lot loaded so that every term counts: some leave unserved, some still
  // queue outside at the end.
  EXPECT_GT(t.unserved, 0U);
  EXPECT_GT(t.queued, 0U);
  EXPECT_GT(t.inside, 0U);

  const auto m = parking::parking_metrics(run);
  EXPECT_TRUE(m["balance_holds"].get<bool>());
  EXPECT_GT(m["throughput_per_h"]["served"].get<double>(), 0.0);
  // The occupancy series: one row a minute, parked never above the peak.
  const std::string csv = parking::occupancy_csv(run);
  std::size_t rows = 0, most = 0;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "t_s,parked,inside,queued");
  while (std::getline(lines, line)) {
    ++rows;
    most = std::max<std::size_t>(most, std::stoul(line.substr(line.find(',') + 1)));
  }
  EXPECT_EQ(rows, static_cast<std::size_t>(run.end_s() / parking::kOccupancyEveryS) + 1);
  EXPECT_LE(most, t.peak_occupancy);
  // metrics.json has the same series, a column per count, the rows of the CSV;
  // each count at each time also from the moves: inside, those that entered by
  // then less those that left; queued, the arrivals by then (the demand) less
  // those that entered; parked, the parked vehicles' stays in their bays open
  // then, which begin when the vehicle arrives in its bay, a moment before the
  // report counts it parked (when its cell tells it so).
  const auto& series = m["occupancy"]["over_time"];
  EXPECT_EQ(series["every_s"].get<double>(), parking::kOccupancyEveryS);
  ASSERT_EQ(series["t_s"].size(), rows);
  std::istringstream again(csv);
  std::getline(again, line);
  const auto by = [](double at, const std::vector<MoveRecord>& records, auto counted) {
    return static_cast<std::size_t>(std::count_if(
        records.begin(), records.end(), [&](const MoveRecord& r) { return counted(r) && r.t_arrive_s <= at; }));
  };
  for (std::size_t k = 0; std::getline(again, line); ++k) {
    const double at = series["t_s"][k].get<double>();
    const auto parked_now = series["parked"][k].get<std::size_t>();
    EXPECT_EQ(line, fmt::format("{:.0f},{},{},{}", at, parked_now, series["inside"][k].get<int>(),
                                series["queued"][k].get<int>()));
    const std::size_t entered = by(at, run.moves(), [](const MoveRecord& r) { return !r.from; });
    const std::size_t left = by(at, run.moves(), [](const MoveRecord& r) { return !r.to; });
    const auto arrived = static_cast<std::size_t>(
        std::count_if(a.vehicles.begin(), a.vehicles.end(), [at](const VehicleSpec& v) { return v.enter_s <= at; }));
    EXPECT_EQ(series["inside"][k].get<std::size_t>(), entered - left) << "t=" << at;
    EXPECT_EQ(series["queued"][k].get<std::size_t>(), arrived - entered) << "t=" << at;
    const auto in_bays =
        static_cast<std::size_t>(std::count_if(parked_stays.begin(), parked_stays.end(), [at](const auto& stay) {
          return stay.first <= at && (!stay.second || at < *stay.second);
        }));
    EXPECT_LE(parked_now, in_bays) << "t=" << at;
    EXPECT_LE(in_bays, parked_now + 1) << "t=" << at;
  }
  EXPECT_NE(parking::occupancy_svg(run).find("<svg"), std::string::npos);
}

// Leaving by the exit nearest the entry at a high load jams the lot for good under
// the priority rule (the inheritance rule's lot flows: test_inheritance_rule.cpp). The
// vehicles in it try one cell, then another (the cells send them round after a
// refusal), so no one wait-for cycle lasts; the monitor still finds the knot, and
// the vehicles it names did not move while it stood (checked on the moves list).
TEST(ParkingLot, AGridlockIsReportedAsADeadlockWithTheVehiclesCaughtInIt) {
  const Scenario s = parse_scenario(
      "map: lot-200.map\nseed: 1\nduration_s: 2700\nprotocol: {tie_break: priority}\n"
      "parking: {rate_per_h: 900, duration_s: 1800, dwell: 'exp:900', exit_choice: nearest}\n",
      "lot.yaml", AFADA_SOURCE_DIR "/parking");
  TrafficRun run(s);
  run.run();
  EXPECT_EQ(run.safety().collisions(), 0U);
  const auto knots = run.deadlocks().deadlocks();
  ASSERT_FALSE(knots.empty());
  EXPECT_GE(run.deadlocks().open(), 1U);
  for (const DeadlockRecord& d : knots) {
    EXPECT_GE(d.vehicles.size(), 2U);
    EXPECT_GE(d.caught, d.vehicles.size());
    // The moves list is in scenario time, the monitor's clock includes the warm-up.
    const double start = d.start_s - run.warmup_s();
    const double end = d.end_s ? *d.end_s - run.warmup_s() : run.end_s();
    for (const MoveRecord& m : run.moves()) {
      if (std::find(d.vehicles.begin(), d.vehicles.end(), m.vehicle) == d.vehicles.end()) continue;
      EXPECT_FALSE(m.t_depart_s > start && m.t_depart_s < end) << "a knot's vehicle moved at " << m.t_depart_s;
    }
  }
  EXPECT_GT(knots.back().caught, knots.back().vehicles.size());  // others wait behind it
  EXPECT_GT(run.deadlocks().stalls().vehicles, 50U);
}

// exit_choice `any`: each vehicle may leave by any exit; the cells pick the one
// nearest its bay. On a two-exit lot both exits serve.
TEST(ParkingLot, AnyExitLeavesByTheNearestToTheBay) {
  const Scenario s = parse_scenario(
      "map: lot-200.map\nseed: 2\nduration_s: 1500\n"
      "parking: {rate_per_h: 400, duration_s: 600, dwell: 'fixed:300', exit_choice: any}\n",
      "lot.yaml", AFADA_SOURCE_DIR "/parking");
  ASSERT_FALSE(s.vehicles.empty());
  EXPECT_EQ(s.vehicles[0].destinations.size(), 2U);
  EXPECT_TRUE(s.vehicles[0].any_one);
  TrafficRun run(s);
  run.run();
  EXPECT_EQ(run.safety().collisions(), 0U);
  // Each vehicle left by an exit at the shortest driving distance from its bay
  // (a BFS of the test's own over the moves the map allows).
  const GridMap& map = s.map;
  const auto distance = [&map](Position from, Position to) {
    std::vector<int> d(map.slot_count(), -1);
    std::deque<Position> q{from};
    d[map.id_of(from).value] = 0;
    while (!q.empty()) {
      const Position p = q.front();
      q.pop_front();
      for (Direction dir : kDirections) {
        const Position n = step(p, dir);
        if (!map.inside(n) || !map.has_cell(n) || d[map.id_of(n).value] >= 0) continue;
        if (!GridMap::move_allowed(map.at(p), map.at(n), dir)) continue;
        d[map.id_of(n).value] = d[map.id_of(p).value] + 1;
        q.push_back(n);
      }
    }
    return d[map.id_of(to).value];
  };
  std::map<std::uint32_t, Position> left_by;
  for (const MoveRecord& m : run.moves()) {
    if (!m.to && m.from) left_by[m.vehicle.value] = *m.from;  // a leave
  }
  const auto outcomes = run.outcomes();
  std::size_t checked = 0;
  for (const auto& [v, exit] : left_by) {
    if (!outcomes[v].bay) continue;
    int best = 1 << 30;
    for (Position e : s.vehicles[v].destinations) best = std::min(best, distance(*outcomes[v].bay, e));
    EXPECT_EQ(distance(*outcomes[v].bay, exit), best) << outcomes[v].name;
    ++checked;
  }
  EXPECT_GT(checked, 10U);
  const parking::ParkingTotals t = parking::parking_totals(run);
  EXPECT_EQ(t.arrivals, t.served + t.unserved + t.queued + t.inside);
  EXPECT_GT(t.served, t.arrivals * 3 / 4);
}

}  // namespace
}  // namespace afada
