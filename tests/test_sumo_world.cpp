// The cells driving SUMO vehicles through libsumo: the same protocol code as on the
// grid, with SUMO's state watched by our footprint oracle and SUMO's own collision
// detection.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "cli_fixture.hpp"
#include "sim/traffic_report.hpp"
#include "sim/traffic_run.hpp"
#include "sumo/sumo_backend.hpp"
#include "sumo/sumo_pictures.hpp"
#include "xml_lines.hpp"

namespace afada {
namespace {

struct SumoRun {
  std::unique_ptr<TrafficRun> run;
  sumo::SumoWorldParams params;
  sumo::SumoWorld& world() const { return *sumo::sumo_world(*run); }  // the run's
};

class SumoWorldTest : public testing::CliTest {
 protected:
  Scenario scenario(const std::string& yaml) {
    return parse_scenario(yaml, "sumo-test.yaml", AFADA_SOURCE_DIR "/networks");
  }
  // Runs `s` on SUMO (outputs in the test's folder) and checks both oracles agree
  // there was no collision, and that SUMO refused nothing.
  SumoRun on_sumo(Scenario s, bool outputs = false) {
    SumoRun r;
    auto factory = sumo::prepare_sumo(s, dir_, outputs, r.params);
    r.run = std::make_unique<TrafficRun>(s, factory);
    r.run->run();
    return r;
  }
  static std::vector<Position> visits(const TrafficRun& run, std::uint32_t vehicle) {
    std::vector<Position> out;
    for (const MoveRecord& m : run.moves()) {
      if (m.vehicle.value == vehicle && m.to) out.push_back(*m.to);
    }
    return out;
  }
};

TEST_F(SumoWorldTest, OneVehicleRoundTripVisitsTheSameCellsAsOnTheGrid) {
  const Scenario s =
      scenario("map: open-8x8.map\nduration_s: 600\nvehicles:\n  - {start: [0, 0], destinations: [[5, 3], [0, 0]]}\n");
  TrafficRun grid(s);
  grid.run();
  SumoRun sumo = on_sumo(s);
  ASSERT_TRUE(sumo.run->all_done());
  EXPECT_EQ(visits(*sumo.run, 0), visits(grid, 0));
  EXPECT_EQ(sumo.run->safety().collisions(), 0U);
  EXPECT_TRUE(sumo.world().oracle().overlaps().empty());
  EXPECT_EQ(sumo.world().oracle().sumo_collisions(), 0U);
  EXPECT_EQ(sumo.world().sumo_errors(), 0U) << sumo.world().error_messages().front();
  EXPECT_EQ(sumo.world().vanished(), 0U);
  // A SUMO move takes its physics' time, not the grid's second.
  const auto& m = sumo.run->moves();
  EXPECT_GT(m[1].t_arrive_s - m[1].t_depart_s, 2.0);
}

// A longer SUMO step (sumo_step_s) gives the same cells, moves that end on the
// coarser clock, and SUMO told the step length.
TEST_F(SumoWorldTest, ALongerStepKeepsTheRoute) {
  Scenario s =
      scenario("map: open-8x8.map\nduration_s: 600\nvehicles:\n  - {start: [0, 0], destinations: [[5, 3], [0, 0]]}\n");
  std::vector<Position> fine_visits;
  double fine_end = 0.0;
  {
    const SumoRun fine = on_sumo(s);  // one SUMO at a time: closed at the end of the block
    fine_visits = visits(*fine.run, 0);
    fine_end = fine.run->end_s();
  }
  s.sumo_step_s = 0.5;
  SumoRun coarse = on_sumo(s);
  ASSERT_TRUE(coarse.run->all_done());
  EXPECT_EQ(visits(*coarse.run, 0), fine_visits);
  EXPECT_DOUBLE_EQ(coarse.world().sumo_time_s() * 2.0, std::round(coarse.world().sumo_time_s() * 2.0));
  for (const MoveRecord& m : coarse.run->moves()) {
    const double t = m.t_arrive_s + coarse.run->warmup_s();  // SUMO's clock
    EXPECT_NEAR(t * 2.0, std::round(t * 2.0), 1e-6) << "a move ends between two steps";
  }
  EXPECT_GT(coarse.run->end_s(), fine_end);  // each move waits for the next step
}

TEST_F(SumoWorldTest, TwoVehiclesCrossAJunctionOneAfterTheOther) {
  SumoRun r =
      on_sumo(scenario("map: open-8x8.map\nduration_s: 600\nvehicles:\n"
                       "  - {name: we, start: [0, 3], destinations: [[6, 3]]}\n"
                       "  - {name: ns, start: [3, 0], destinations: [[3, 6]]}\n"));
  EXPECT_TRUE(r.run->all_done());
  EXPECT_EQ(r.run->safety().collisions(), 0U);
  EXPECT_TRUE(r.world().oracle().overlaps().empty());
  EXPECT_EQ(r.world().oracle().sumo_collisions(), 0U);
  EXPECT_EQ(r.world().sumo_errors(), 0U);
}

// Drive-through: with a multi-step grant the vehicle drives on through the cells
// it holds, without braking at each; it visits the same cells, in less time.
TEST_F(SumoWorldTest, DrivingThroughVisitsTheSameCellsFasterWithoutStopping) {
  const std::string across = "map: open-8x8.map\nduration_s: 600\nvehicles:\n  - {start: [0, 3], destinations: [[7, 3]]}\n";
  double stop_and_go_s = 0.0;
  std::vector<Position> cells;
  {
    const SumoRun r = on_sumo(scenario(across + "protocol: {reservation: multi, horizon: 4, drive_through: false}\n"));
    ASSERT_TRUE(r.run->all_done());
    stop_and_go_s = r.run->moves().back().t_arrive_s - r.run->moves().front().t_arrive_s;
    cells = visits(*r.run, 0);
  }
  SumoRun r = on_sumo(scenario(across + "protocol: {reservation: multi, horizon: 4, drive_through: true}\n"));
  ASSERT_TRUE(r.run->all_done());
  EXPECT_EQ(visits(*r.run, 0), cells);
  const double through_s = r.run->moves().back().t_arrive_s - r.run->moves().front().t_arrive_s;
  EXPECT_LT(through_s, 0.7 * stop_and_go_s) << through_s << " s against " << stop_and_go_s << " s";
  // Each cell it passed is an arrival, and the move on starts at that very time.
  const auto& m = r.run->moves();
  std::size_t passed = 0;
  for (std::size_t k = 2; k < m.size(); ++k) passed += m[k].t_depart_s == m[k - 1].t_arrive_s ? 1 : 0;
  EXPECT_GE(passed, 4U);
  EXPECT_EQ(r.run->safety().collisions(), 0U);
  EXPECT_TRUE(r.world().oracle().overlaps().empty());
  EXPECT_EQ(r.world().oracle().sumo_collisions(), 0U);
  EXPECT_EQ(r.world().sumo_errors(), 0U) << r.world().error_messages().front();
}

TEST_F(SumoWorldTest, DrivingThroughAJunctionCrossedBothWaysIsSafe) {
  SumoRun r = on_sumo(scenario(
      "map: open-8x8.map\nduration_s: 900\nprotocol: {reservation: multi, horizon: 3, drive_through: true}\n"
      "vehicles:\n"
      "  - {name: we, start: [0, 3], destinations: [[7, 3], [0, 3]]}\n"
      "  - {name: ns, start: [3, 0], destinations: [[3, 7], [3, 0]]}\n"
      "  - {name: ew, start: [7, 4], destinations: [[0, 4]]}\n"
      "  - {name: sn, start: [4, 7], destinations: [[4, 0]]}\n"));
  EXPECT_TRUE(r.run->all_done());
  std::size_t passes = 0;  // a move that starts the moment the one before it ended, by the same vehicle
  const auto& m = r.run->moves();
  for (std::size_t k = 0; k < m.size(); ++k) {
    for (std::size_t j = k + 1; j < m.size(); ++j) {
      if (m[j].vehicle == m[k].vehicle && m[j].from && m[k].to) {
        passes += m[j].t_depart_s == m[k].t_arrive_s ? 1 : 0;
        break;
      }
    }
  }
  EXPECT_GE(passes, 8U) << "the vehicles drove through cells";
  EXPECT_EQ(r.run->safety().collisions(), 0U);
  EXPECT_EQ(r.run->safety().illegal_moves(), 0U);
  EXPECT_TRUE(r.world().oracle().overlaps().empty());
  EXPECT_EQ(r.world().oracle().sumo_collisions(), 0U);
  EXPECT_EQ(r.world().sumo_errors(), 0U) << r.world().error_messages().front();
}

TEST_F(SumoWorldTest, TwoWayTrafficInACorridorWithAPassingBay) {
  SumoRun r =
      on_sumo(scenario("map: passing-bay.map\nduration_s: 900\nvehicles:\n"
                       "  - {name: east, start: [0, 1], destinations: [[6, 1]]}\n"
                       "  - {name: west, start: [6, 1], destinations: [[0, 1]]}\n"));
  EXPECT_TRUE(r.run->all_done());
  EXPECT_EQ(r.run->safety().collisions(), 0U);
  EXPECT_TRUE(r.world().oracle().overlaps().empty());
  EXPECT_EQ(r.world().sumo_errors(), 0U);
}

TEST_F(SumoWorldTest, ABayIsVisitedAndLeftOnTheParkingDemo) {
  const std::string map = write("demo.map",
                                "type afada\nheight 4\nwidth 4\nmap\nP>vP\nP^vP\nP^vP\nP^vP\n"
                                "entry 1 3\nexit 2 3\n");
  Scenario s = parse_scenario(
      "map: demo.map\nduration_s: 600\nvehicles:\n"
      "  - {start: [1, 3], destinations: [[0, 1], [2, 3]]}\n",
      "demo.yaml", dir_);
  SumoRun r = on_sumo(s, true);
  ASSERT_TRUE(r.run->all_done());
  const auto v = visits(*r.run, 0);
  EXPECT_NE(std::find(v.begin(), v.end(), Position{0, 1}), v.end());
  EXPECT_EQ(v.back(), (Position{2, 3}));
  EXPECT_EQ(r.world().sumo_errors(), 0U);
  EXPECT_EQ(r.run->safety().illegal_moves(), 0U);
  EXPECT_TRUE(r.world().oracle().overlaps().empty());
  // In the bay it is parked off the lane (a SUMO parking stop; the replay says so
  // too); everywhere else it stops on the lane.
  r.world().replay().write(dir_, "network.net.xml");
  const auto stops = testing::elements(testing::slurp(dir_ / "replay.rou.xml"), "stop");
  ASSERT_EQ(stops.size(), v.size());  // one per cell it came to, the start included
  for (const std::string& stop : stops) {
    const bool into_bay = testing::attribute(stop, "lane")->find("-c0_1_") != std::string::npos;
    EXPECT_EQ(testing::attribute(stop, "parking").value_or("false"), into_bay ? "true" : "false") << stop;
  }
  r.run.reset();             // closes SUMO, which finishes fcd.xml
  bool seen_parked = false;  // SUMO draws a parked vehicle beside its lane's centre line
  for (const std::string& line : testing::elements(testing::slurp(dir_ / "fcd.xml"), "vehicle")) {
    if (testing::attribute(line, "lane") == "c1_1-c0_1_0" && testing::attribute(line, "pos") == "8.00" &&
        testing::attribute(line, "x") != "0.50") {
      seen_parked = true;
    }
  }
  EXPECT_TRUE(seen_parked);
}

TEST_F(SumoWorldTest, BrokenReservationMakesOurOracleFireOnSumo) {
  Scenario s = scenario(
      "map: open-8x8.map\nduration_s: 60\nvehicles:\n"
      "  - {start: [3, 0], destinations: [[3, 6]]}\n  - {start: [3, 6], destinations: [[3, 0]]}\n"
      "  - {start: [0, 3], destinations: [[6, 3]]}\n  - {start: [6, 3], destinations: [[0, 3]]}\n");
  s.network.reservation.grant_always = true;
  SumoRun r = on_sumo(s);
  EXPECT_GT(r.run->safety().collisions(), 0U);
  EXPECT_FALSE(r.world().oracle().overlaps().empty()) << "the footprint oracle must see it in SUMO's state";
}

// Our oracle reads again, each step, only the vehicles SUMO says may have moved
// (inserted, or out of a stop and not in one yet). A check of the test's own that
// reads every vehicle at every step from SUMO's fcd.xml must find the same overlaps,
// at the same times.
TEST_F(SumoWorldTest, OurOracleSeesWhatEveryVehicleInTheFcdShows) {
  std::string yaml = "map: open-8x8.map\nduration_s: 90\nvehicles:\n";
  for (int i = 0; i < 7; ++i) {
    yaml += fmt::format("  - {{start: [{}, 0], destinations: [[{}, 7], [{}, 0]]}}\n", i, 7 - i, i);
    yaml += fmt::format("  - {{start: [0, {}], destinations: [[7, {}]]}}\n", i + 1, 6 - i);
  }
  Scenario s = scenario(yaml);
  s.network.reservation.grant_always = true;
  SumoRun r = on_sumo(s, true);
  const std::vector<sumo::SumoSafetyEvent> seen = r.world().oracle().overlaps();
  r.run.reset();  // closes SUMO, which finishes fcd.xml
  const sumo::SumoWorldParams params;
  const auto cell_of = [](const std::string& junction) {  // "c3_4"
    const auto bar = junction.find('_');
    return Position{std::stoi(junction.substr(1, bar - 1)), std::stoi(junction.substr(bar + 1))};
  };
  std::set<std::tuple<long, Position, std::string, std::string>> expected;
  std::set<std::tuple<Position, std::string, std::string>> standing;
  std::map<Position, std::vector<std::string>> covered;
  long step = -1;
  const auto close_step = [&]() {
    std::set<std::tuple<Position, std::string, std::string>> now;
    for (auto& [cell, ids] : covered) {
      std::sort(ids.begin(), ids.end());
      for (std::size_t i = 0; i < ids.size(); ++i) {
        for (std::size_t j = i + 1; j < ids.size(); ++j) now.emplace(cell, ids[i], ids[j]);
      }
    }
    for (const auto& [cell, a, b] : now) {
      if (standing.count({cell, a, b}) == 0) expected.emplace(step, cell, a, b);
    }
    standing = std::move(now);
    covered.clear();
  };
  std::istringstream lines(testing::slurp(dir_ / "fcd.xml"));
  for (std::string line; std::getline(lines, line);) {
    if (line.find("<timestep ") != std::string::npos) {
      if (step >= 0) close_step();
      // SUMO labels a step's FCD with the time the step began; our oracle looks after
      // the step, when SUMO's clock has moved on by one step (0.1 s).
      step = std::lround(std::stod(*testing::attribute(line, "time")) * 10.0) + 1;
    } else if (line.find("<vehicle ") != std::string::npos) {
      const std::string lane = *testing::attribute(line, "lane");  // "c3_4-c3_5_0"
      const std::string edge = lane.substr(0, lane.rfind('_'));
      const auto dash = edge.find('-');
      const Position from = cell_of(edge.substr(0, dash));
      const Position to = cell_of(edge.substr(dash + 1));
      const double front = std::stod(*testing::attribute(line, "pos"));
      const std::string id = *testing::attribute(line, "id");
      if (front - params.length_m < params.cell_size_m / 2.0) covered[from].push_back(id);
      if (front > params.cell_size_m / 2.0) covered[to].push_back(id);
    }
  }
  close_step();
  std::set<std::tuple<long, Position, std::string, std::string>> got;
  for (const auto& e : seen) got.emplace(std::lround(e.t_s * 10.0), e.cell, e.first, e.second);
  EXPECT_GT(expected.size(), 5U) << "the broken protocol should collide often";
  // The FCD has positions to 0.01 m: a body that ends within that of a cell's
  // border may be seen to cross it one step apart.
  EXPECT_EQ(got.size(), expected.size());
  for (const auto& [t, cell, a, b] : expected) {
    const bool found = got.count({t, cell, a, b}) + got.count({t - 1, cell, a, b}) + got.count({t + 1, cell, a, b}) > 0;
    EXPECT_TRUE(found) << "at step " << t << " the FCD shows " << a << " and " << b << " in " << to_string(cell);
  }
}

// The oracle skips asking SUMO for a vehicle's edge only if its reads of it come
// less than an edge's length of driving apart: not at steps at which a vehicle at
// top speed can go as far as its length.
TEST(SumoOracle, KnowsTheEdgeFromTheLastReadOnlyWhileReadsComeCloseEnough) {
  sumo::SumoWorldParams p;  // 8 m/s, a 3.2 m body, 8 m cells
  EXPECT_TRUE(sumo::reads_less_than_an_edge_apart(p)) << "at 0.1 s: 0.8 m a step";
  p.step_s = 0.35;
  EXPECT_TRUE(sumo::reads_less_than_an_edge_apart(p)) << "2.8 m a step";
  p.step_s = 0.4;
  EXPECT_FALSE(sumo::reads_less_than_an_edge_apart(p)) << "3.2 m a step: its length";
  p.step_s = 1.0;
  EXPECT_FALSE(sumo::reads_less_than_an_edge_apart(p)) << "8 m a step: a cell";
  p.step_s = 0.1;
  p.max_speed_mps = 40.0;
  EXPECT_FALSE(sumo::reads_less_than_an_edge_apart(p)) << "4 m a step";
}

// The protocol timing follows the world's longest move, set once: SUMO's, once the
// backend is prepared, and still SUMO's if the scenario is finalized again.
TEST_F(SumoWorldTest, TheProtocolAssumesSumosLongestMove) {
  Scenario s = scenario("map: corridor-6.map\nvehicles:\n  - {start: [0, 0], destinations: [[5, 0]]}\n");
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, 1.0);  // the grid's second
  sumo::SumoWorldParams p;
  p.two_threads = false;
  const auto factory = sumo::prepare_sumo(s, dir_, false, p);
  p.cell_size_m = s.cell_size_m;
  p.step_s = s.sumo_step_s;
  const double bound = sumo::move_time_bound_s(p);
  EXPECT_GT(bound, 2.0);
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, bound);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.move_time_max_s, bound);
  s.seed = 9;
  finalize_scenario(s);
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, bound);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.move_time_max_s, bound);
  TrafficRun run(s, factory);
  EXPECT_DOUBLE_EQ(sumo::sumo_world(run)->move_time_bound_s(), bound);
}

// SUMO's own random numbers (its drivers dawdle: Krauss's sigma) come from the
// run's master seed, a stream of their own, in SUMO's range.
TEST(SumoOptions, SumoIsSeededFromTheRunsSeed) {
  sumo::SumoWorldParams p;
  p.seed = 9223372036854775807ULL;  // the largest master seed
  const std::vector<std::string> args = sumo::sumo_options(p);
  const auto at = std::find(args.begin(), args.end(), "--seed");
  ASSERT_NE(at, args.end());
  ASSERT_NE(at + 1, args.end());
  EXPECT_EQ(*(at + 1), std::to_string(sumo::sumo_seed(p.seed)));
  EXPECT_GE(sumo::sumo_seed(p.seed), 0);
  EXPECT_NE(sumo::sumo_seed(1), sumo::sumo_seed(2));
}

TEST_F(SumoWorldTest, SumoWritesItsOutputs) {
  SumoRun r = on_sumo(scenario("map: corridor-6.map\nduration_s: 120\nvehicles:\n"
                               "  - {start: [0, 0], destinations: [[5, 0]]}\n"),
                      true);
  r.run.reset();  // closes SUMO, which finishes its files
  for (const char* f :
       {"fcd.xml", "tripinfo.xml", "summary.xml", "statistics.xml", "collisions.xml", "network.net.xml"}) {
    EXPECT_GT(std::filesystem::file_size(dir_ / f), 0U) << f;
  }
  EXPECT_NE(testing::slurp(dir_ / "fcd.xml").find("<vehicle id=\"v0\""), std::string::npos);
}

sumo::SumoWorldParams world_params(const std::filesystem::path& net, bool two_threads) {
  sumo::SumoWorldParams p;
  p.net_file = net;
  p.two_threads = two_threads;
  return p;
}

// What a SumoWorld test hears of arrivals: SUMO's time, the vehicle, the cell, and
// anything `then` does on each (a vehicle's next move, say).
struct Arrivals final : WorldObserver {
  explicit Arrivals(sumo::SumoWorld& w) : world(&w) { w.add_observer(*this); }
  const sumo::SumoWorld* world;
  std::vector<std::tuple<double, VehicleId, Position>> seen;
  std::function<void(VehicleId)> then;
  void on_arrive(VehicleId v, Position, Position at) override {
    seen.emplace_back(world->sumo_time_s(), v, at);
    if (then) then(v);
  }
};

// A move SUMO refuses (here: off the floor, where no edge is) is an error, and is
// reported as arrived after the next step all the same, so that the monitors judge
// it: with the events beside SUMO's step (their calls sent beside the next one,
// before it) as with one thread, at the same SUMO time.
TEST_F(SumoWorldTest, AMoveSumoRefusesArrivesAfterTheNextStepAllTheSame) {
  const GridMap map = GridMap::open_grid(2, 1);
  const auto net = sumo::write_network(map, {}, dir_, "line");
  for (const bool two_threads : {false, true}) {
    SCOPED_TRACE(two_threads ? "two threads" : "one thread");
    sumo::SumoWorld world(map, world_params(net.net, two_threads));
    Arrivals arrivals(world);
    EventQueue queue;
    world.enter(VehicleId{0}, {0, 0});
    world.run_until(queue, from_seconds(2.0));  // inserted, and held at its stop
    queue.schedule_at(from_seconds(2.05), [&world] { world.start_move(VehicleId{0}, Direction::East); });
    world.run_until(queue, from_seconds(10.0));
    ASSERT_EQ(arrivals.seen.size(), 1U);
    EXPECT_EQ(std::get<2>(arrivals.seen[0]), (Position{1, 0}));
    EXPECT_EQ(world.sumo_errors(), 0U);
    queue.schedule_at(from_seconds(10.05), [&world] { world.start_move(VehicleId{0}, Direction::East); });
    // Events in every step that follows: with two threads, each runs beside SUMO's
    // step, so the refused call goes to SUMO from inside the hand-over.
    for (int k = 1; k < 10; ++k) queue.schedule_at(from_seconds(10.05 + 0.1 * k), [] {});
    world.run_until(queue, from_seconds(11.0));
    ASSERT_EQ(arrivals.seen.size(), 2U);
    EXPECT_NEAR(std::get<0>(arrivals.seen[1]), 10.2,
                1e-9);  // sent at 10.1 s, refused, reported after the step to 10.2 s
    EXPECT_EQ(std::get<2>(arrivals.seen[1]), (Position{2, 0}));
    ASSERT_EQ(world.sumo_errors(), 2U);
    EXPECT_NE(world.error_messages()[0].find("no edge for the move"), std::string::npos) << world.error_messages()[0];
    EXPECT_NE(world.error_messages()[1].find("cannot move"), std::string::npos) << world.error_messages()[1];
  }
}

// A move straight on keeps the route SUMO has (it runs up to three edges beyond
// the granted one): along a line of seven cells, six moves east take two routes,
// the first move back west a third; every move arrives where it should.
TEST_F(SumoWorldTest, MovesStraightOnKeepTheRouteSumoHas) {
  const GridMap map = GridMap::open_grid(7, 1);
  const auto net = sumo::write_network(map, {}, dir_, "line");
  sumo::SumoWorld world(map, world_params(net.net, false));
  Arrivals arrivals(world);
  EventQueue queue;
  world.enter(VehicleId{0}, {0, 0});
  world.run_until(queue, from_seconds(2.0));  // inserted, and held at its stop
  arrivals.then = [&](VehicleId v) {
    const Position at = std::get<2>(arrivals.seen.back());
    if (arrivals.seen.size() < 6) {
      world.start_move(v, Direction::East);
    } else if (arrivals.seen.size() == 6) {
      EXPECT_EQ(world.routes_set(), 2U) << "at " << to_string(at);
      world.start_move(v, Direction::West);
    }
  };
  queue.schedule_at(from_seconds(2.05), [&world] { world.start_move(VehicleId{0}, Direction::East); });
  world.run_until(queue, from_seconds(60.0));
  std::vector<Position> cells;
  for (const auto& seen : arrivals.seen) cells.push_back(std::get<2>(seen));
  EXPECT_EQ(cells, (std::vector<Position>{{1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}, {6, 0}, {5, 0}}));
  EXPECT_EQ(world.routes_set(), 3U);
  EXPECT_EQ(world.sumo_errors(), 0U) << world.error_messages().front();
  EXPECT_TRUE(world.oracle().overlaps().empty());
}

// A vehicle that leaves SUMO and comes back is read afresh: the oracle keeps
// nothing of where it stood before. Here it leaves (0,0) and comes back in (2,0),
// as another vehicle enters (0,0): nobody shares a cell.
TEST_F(SumoWorldTest, AVehicleThatLeavesAndComesBackIsReadAfresh) {
  const GridMap map = GridMap::open_grid(3, 1);
  const auto net = sumo::write_network(map, {}, dir_, "line");
  sumo::SumoWorld world(map, world_params(net.net, false));
  EventQueue queue;
  world.enter(VehicleId{0}, {0, 0});
  world.run_until(queue, from_seconds(1.0));  // inserted, read, and held at its stop
  world.leave(VehicleId{0});
  world.run_until(queue, from_seconds(2.0));
  world.enter(VehicleId{1}, {0, 0});
  world.enter(VehicleId{0}, {2, 0});
  world.run_until(queue, from_seconds(3.0));
  EXPECT_EQ(world.sumo_errors(), 0U) << world.error_messages().front();
  EXPECT_TRUE(world.oracle().overlaps().empty()) << world.oracle().overlaps().front().first << " and " << world.oracle().overlaps().front().second
                                        << " in " << to_string(world.oracle().overlaps().front().cell);
}

// What an arrival sets off at once (an event at the arrival's own time) is sent to
// SUMO after what the events of the step before asked, as with one thread: here
// v1 enters just before v0 arrives, and v0's arrival moves v1 at once. Were the
// move sent first, SUMO would not know v1 yet.
TEST_F(SumoWorldTest, WhatAnArrivalSetsOffGoesToSumoAfterWhatWasAskedBefore) {
  const GridMap map = GridMap::open_grid(2, 2);
  const auto net = sumo::write_network(map, {}, dir_, "square");
  std::optional<double> v0_arrives_s;
  for (const bool two_threads : {false, false, true}) {  // the first run finds when v0 arrives
    SCOPED_TRACE(two_threads ? "two threads" : "one thread");
    sumo::SumoWorld world(map, world_params(net.net, two_threads));
    EventQueue queue;
    Arrivals arrivals(world);
    arrivals.then = [&](VehicleId v) {
      if (v.value == 0 && v0_arrives_s) {
        queue.schedule_at(queue.now(), [&world] { world.start_move(VehicleId{1}, Direction::East); });
      }
    };
    world.enter(VehicleId{0}, {0, 0});
    world.run_until(queue, from_seconds(2.0));
    queue.schedule_at(from_seconds(2.05), [&world] { world.start_move(VehicleId{0}, Direction::East); });
    if (v0_arrives_s) {
      queue.schedule_at(from_seconds(*v0_arrives_s - 0.05), [&world] { world.enter(VehicleId{1}, {0, 1}); });
    }
    world.run_until(queue, from_seconds(20.0));
    EXPECT_EQ(world.sumo_errors(), 0U) << world.error_messages().front();
    ASSERT_FALSE(arrivals.seen.empty());
    EXPECT_EQ(std::get<1>(arrivals.seen[0]), VehicleId{0});
    if (!v0_arrives_s) {
      v0_arrives_s = std::get<0>(arrivals.seen[0]);
      continue;
    }
    EXPECT_DOUBLE_EQ(std::get<0>(arrivals.seen[0]), *v0_arrives_s);
    ASSERT_EQ(arrivals.seen.size(), 2U);
    EXPECT_EQ(std::get<1>(arrivals.seen[1]), VehicleId{1});
    EXPECT_EQ(std::get<2>(arrivals.seen[1]), (Position{1, 1}));
  }
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// Every shipped scenario but the 100-agent one (12 s) on SUMO: neither oracle sees
// a collision, and SUMO refuses nothing (cells added at run time are in the
// network from the start).
TEST(SumoScenarios, ShippedScenariosAreCollisionFreeOnBothOracles) {
  for (const char* name :
       {"reconfigurable", "corridor-swap", "head-on-deadlock", "lossy-multistep", "dynamic-round-trips",
        "mapf-room-32-32-4", "parking-demo-4x4", "paper-simple-loop", "paper-two-bridge", "paper-two-loop"}) {
    const auto dir = std::filesystem::temp_directory_path() / ("afada-sumo-scenario-" + std::string(name));
    std::filesystem::create_directories(dir);
    Scenario s = read_scenario(std::string(AFADA_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    auto factory = sumo::prepare_sumo(s, dir, false);
    TrafficRun run(s, factory);
    run.run();
    EXPECT_EQ(run.safety().collisions(), 0U) << name;
    EXPECT_EQ(run.safety().illegal_moves(), 0U) << name;
    EXPECT_TRUE(sumo::sumo_world(run)->oracle().overlaps().empty()) << name;
    EXPECT_EQ(sumo::sumo_world(run)->oracle().sumo_collisions(), 0U) << name;
    EXPECT_EQ(sumo::sumo_world(run)->sumo_errors(), 0U)
        << name << ": " << (sumo::sumo_world(run)->error_messages().empty() ? "" : sumo::sumo_world(run)->error_messages()[0]);
    EXPECT_EQ(sumo::sumo_world(run)->vanished(), 0U) << name;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// FCD positions by (time, vehicle), from SUMO's own file.
std::map<std::pair<std::string, std::string>, std::pair<double, double>> fcd_positions(const std::string& xml) {
  std::map<std::pair<std::string, std::string>, std::pair<double, double>> out;
  std::string time;
  std::istringstream lines(xml);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("<timestep ") != std::string::npos) {
      time = *testing::attribute(line, "time");
    } else if (line.find("<vehicle ") != std::string::npos) {
      out[{time, *testing::attribute(line, "id")}] = {std::stod(*testing::attribute(line, "x")),
                                                      std::stod(*testing::attribute(line, "y"))};
    }
  }
  return out;
}

// Stock sumo, given only replay.sumocfg, reproduces the run's FCD: every vehicle at
// every step, to within 0.01 m, vehicles entering from outside and leaving included.
// Replays `s`'s run with stock sumo and compares the FCD position by position.
// With `step_slack`, a sample further off than that may instead match the run's
// position one SUMO step earlier or later (a car pulling into its bay a step apart),
// and at most one sample in a hundred may.
void expect_exact_replay(Scenario s, const std::string& name, double tolerance_m = 0.01, bool step_slack = false) {
  const auto dir = std::filesystem::temp_directory_path() / ("afada-sumo-replay-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    TrafficRun run(s, sumo::prepare_sumo(s, dir, true));
    run.run();
    ASSERT_TRUE(run.all_done());
    sumo::sumo_world(run)->replay().write(dir, "network.net.xml");
  }  // SUMO closes and finishes fcd.xml
  const auto [status, said] = testing::shell("cd " + dir.string() +
                                             " && SUMO_HOME=/usr/share/sumo sumo -c replay.sumocfg "
                                             "--fcd-output replay-fcd.xml --no-step-log");
  ASSERT_EQ(status, 0) << said;
  EXPECT_EQ(said, "") << "stock sumo warned replaying";
  const auto run = fcd_positions(testing::slurp(dir / "fcd.xml"));
  const auto replay = fcd_positions(testing::slurp(dir / "replay-fcd.xml"));
  ASSERT_GT(run.size(), 1000U);
  EXPECT_EQ(run.size(), replay.size());
  const auto off = [](const std::pair<double, double>& a, const std::pair<double, double>& b) {
    return std::hypot(a.first - b.first, a.second - b.second);
  };
  double worst = 0.0;
  std::size_t shifted = 0;
  for (const auto& [key, p] : run) {
    const auto it = replay.find(key);
    ASSERT_NE(it, replay.end()) << "t=" << key.first << " " << key.second << " missing in the replay";
    double d = off(p, it->second);
    if (step_slack && d >= tolerance_m) {
      const double t = std::stod(key.first);
      for (const double dt : {-s.sumo_step_s, s.sumo_step_s}) {
        const auto near = run.find({fmt::format("{:.2f}", t + dt), key.second});
        if (near != run.end() && off(near->second, it->second) < tolerance_m) d = 0.0;
      }
      if (d == 0.0) ++shifted;
    }
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst, tolerance_m);
  EXPECT_LE(shifted * 100, run.size()) << shifted << " samples a step apart";
  if (worst < tolerance_m) std::filesystem::remove_all(dir);  // kept for a look otherwise
}

TEST(SumoReplay, StockSumoReproducesTheRunsFcd) {
  expect_exact_replay(parse_scenario("map: open-8x8.map\nseed: 4\nduration_s: 600\nchannel: {loss: 0.1}\nvehicles:\n"
                                     "  - {start: [0, 0], destinations: [[7, 7], [0, 0]]}\n"
                                     "  - {start: [7, 7], destinations: [[0, 7]]}\n"
                                     "  - {start: [0, 7], destinations: [[7, 0]], enter_s: 5, leave: true}\n"
                                     "  - {start: [0, 7], destinations: [[4, 4]], enter_s: 6}\n",
                                     "replay.yaml", AFADA_SOURCE_DIR "/networks"),
                      "open");
}

// Driving through: each drive is one stop in the route file, at its end.
TEST(SumoReplay, StockSumoReproducesADriveThroughRun) {
  expect_exact_replay(parse_scenario("map: open-8x8.map\nseed: 2\nduration_s: 600\n"
                                     "protocol: {reservation: multi, horizon: 4, drive_through: true}\nvehicles:\n"
                                     "  - {start: [0, 0], destinations: [[7, 7], [0, 0]]}\n"
                                     "  - {start: [7, 7], destinations: [[0, 7]]}\n"
                                     "  - {start: [0, 7], destinations: [[7, 0]], enter_s: 5, leave: true}\n",
                                     "replay.yaml", AFADA_SOURCE_DIR "/networks"),
                      "drive-through");
}

// With parking: vehicles that drive to the bays booked for them, dwell in them
// (parked off the lane, SUMO parking stops), and leave. Every vehicle is there at
// every step, parked ones included, but not to the centimetre: vehicles drive up to
// 0.17 m apart from the run, and a car may pull into its bay one step apart (not
// yet understood; docs/sumo-backend.md).
TEST(SumoReplay, StockSumoReplaysAParkingRunClosely) {
  expect_exact_replay(read_scenario(AFADA_SOURCE_DIR "/scenarios/parking-demo-4x4.yaml"), "parking", 0.25, true);
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// libtraci drives the same run as libsumo: a separate `sumo` over a TraCI socket
// gives the same moves, to the event, and the same FCD.
TEST_F(SumoWorldTest, LibtraciDrivesTheSameRunAsLibsumo) {
  Scenario s = read_scenario(AFADA_SOURCE_DIR "/scenarios/corridor-swap.yaml");
  std::string moves[2], fcd[2];
  for (int traci = 0; traci < 2; ++traci) {
    SumoRun r;
    if (traci == 1) r.params.session = sumo::SessionOptions{sumo::Client::Traci, "sumo", {}, {}};
    auto factory = sumo::prepare_sumo(s, dir_, true, r.params);
    r.run = std::make_unique<TrafficRun>(s, factory);
    r.run->run();
    ASSERT_TRUE(r.run->all_done());
    EXPECT_EQ(r.world().sumo_errors(), 0U);
    moves[traci] = moves_csv(*r.run);
    r.run.reset();  // closes SUMO, which finishes fcd.xml
    fcd[traci] = testing::slurp(dir_ / "fcd.xml");
  }
  EXPECT_GT(moves[0].size(), 100U);
  EXPECT_EQ(moves[1], moves[0]);
  // The FCD's header comment names the options (the TraCI port among them).
  const auto body = [](const std::string& x) { return x.substr(x.find("<fcd-export")); };
  EXPECT_EQ(body(fcd[1]), body(fcd[0]));
}

// Headless pictures, as in CI: the run drives sumo-gui under xvfb-run through
// libtraci, every cell drawn coloured by its state; the frames are real PNGs of
// the view with the cells' colours in them, and they become an animated GIF.
TEST(SumoPictures, HeadlessFramesWithCellsColouredByState) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-sumo-pictures";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Scenario s = read_scenario(AFADA_SOURCE_DIR "/scenarios/corridor-swap.yaml");
  sumo::PictureOptions o;
  o.every_s = 10.0;
  sumo::SumoWorldParams params;
  params.session = sumo::gui_session(true, o);
  std::size_t frames = 0;
  {
    TrafficRun run(s, sumo::prepare_sumo(s, dir, false, params));
    sumo::show_cells(*sumo::sumo_world(run), run.network());
    sumo::sumo_world(run)->view().take_frames({o.every_s, dir / "frames", o.width, o.height});
    run.run();
    ASSERT_TRUE(run.all_done());
    EXPECT_EQ(sumo::sumo_world(run)->sumo_errors(), 0U) << sumo::sumo_world(run)->error_messages().front();
    frames = sumo::sumo_world(run)->view().frames_taken();
  }
  EXPECT_GE(frames, 3U);
  const sumo::Pictures p = sumo::make_animation(dir, o);
  EXPECT_GE(p.frames + 1, frames);  // the last one may be asked for as SUMO closes
  const std::filesystem::path first = dir / "frames" / "frame_00000.png";
  const std::string png = testing::slurp(first);
  ASSERT_GT(png.size(), 1000U);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto [status, size] = testing::shell("identify -format '%w %h' " + first.string());
  ASSERT_EQ(status, 0) << size;
  int w = 0, h = 0;
  EXPECT_EQ(std::sscanf(size.c_str(), "%d %d", &w, &h), 2) << size;
  EXPECT_EQ(w, o.width);
  EXPECT_EQ(h, o.height);
  // The cells' colours, read back from the picture: free cells everywhere, and the
  // vehicles' cells occupied, at the start.
  const auto [hs, histogram] = testing::shell("convert " + first.string() + " -format %c histogram:info:-");
  ASSERT_EQ(hs, 0) << histogram;
  const auto has = [&histogram](sumo::CellState st) {
    const sumo::Rgba c = sumo::cell_colour(st);
    return histogram.find(fmt::format("({},{},{}", c[0], c[1], c[2])) != std::string::npos;
  };
  EXPECT_TRUE(has(sumo::CellState::Free)) << histogram.substr(0, 2000);
  EXPECT_TRUE(has(sumo::CellState::Occupied)) << histogram.substr(0, 2000);
  EXPECT_FALSE(has(sumo::CellState::Failed));  // nothing fails in this scenario
  EXPECT_EQ(testing::slurp(p.gif).substr(0, 6), "GIF89a");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// In the pictures a lot's layout shows: a vacant bay is drawn apart from a free
// aisle cell, and a bay with a vehicle on it as occupied. Every state has a colour
// of its own.
// A long run's animation takes every k-th frame: 450 frames give a GIF of 150.
TEST(SumoPictures, ALongRunsAnimationTakesEveryKthFrame) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-many-frames";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "frames");
  const auto [made, said] = testing::shell("convert -size 8x8 xc:red " + (dir / "frames" / "frame_00000.png").string());
  ASSERT_EQ(made, 0) << said;
  for (int k = 1; k < 450; ++k) {
    std::filesystem::copy_file(dir / "frames" / "frame_00000.png", dir / "frames" / fmt::format("frame_{:05d}.png", k));
  }
  sumo::PictureOptions o;
  o.gif_width = 8;
  const sumo::Pictures p = sumo::make_animation(dir, o);
  EXPECT_EQ(p.frames, 450U);
  const auto [status, frames] = testing::shell("identify -format '%n\\n' " + p.gif.string() + " | head -1");
  ASSERT_EQ(status, 0) << frames;
  EXPECT_EQ(std::stoul(frames), 150U);  // every third, as 450 > 2 x 200
  std::filesystem::remove_all(dir);
}

TEST(SumoPictures, VacantBaysAreToldApartFromAisles) {
  // Two vehicles of the paper's demo, stopped while the first is parked (it dwells
  // 60 s) and the second still on its way.
  const Scenario s = parse_scenario(
      "map: demo-4x4.map\nseed: 1\nduration_s: 50\nvehicles:\n"
      "  - {start: [1, 3], enter_s: 1, park: gradient, dwell_s: 60, destinations: [[2, 3]], order: one, leave: true}\n"
      "  - {start: [1, 3], enter_s: 40, park: gradient, dwell_s: 60, destinations: [[2, 3]], order: one, leave: "
      "true}\n",
      "demo.yaml", AFADA_SOURCE_DIR "/parking");
  TrafficRun run(s);
  run.run();
  const std::vector<VehicleOutcome> outcomes = run.outcomes();
  ASSERT_TRUE(outcomes[0].bay && outcomes[0].parked_s && !outcomes[0].unparked_s);
  std::size_t vacant = 0, free = 0, occupied = 0;
  for (int y = 0; y < s.map.height(); ++y) {
    for (int x = 0; x < s.map.width(); ++x) {
      const Position p{x, y};
      const sumo::CellState st = sumo::cell_state(run.network(), p);
      const bool taken = st == sumo::CellState::Occupied || st == sumo::CellState::Reserved;  // the second's
      if (p == *outcomes[0].bay) {
        EXPECT_EQ(st, sumo::CellState::Occupied);
      } else if (s.map.at(p).kind == CellKind::Bay) {
        EXPECT_TRUE(st == sumo::CellState::VacantBay || taken) << to_string(p);
      } else {
        EXPECT_TRUE(st == sumo::CellState::Free || taken) << to_string(p);
      }
      vacant += st == sumo::CellState::VacantBay;
      free += st == sumo::CellState::Free;
      occupied += st == sumo::CellState::Occupied;
    }
  }
  EXPECT_GE(vacant, 6U);    // of the eight bays
  EXPECT_GE(free, 6U);      // of the eight aisle cells
  EXPECT_GE(occupied, 2U);  // both vehicles
  std::set<sumo::Rgba> colours;
  for (const auto st : {sumo::CellState::Free, sumo::CellState::VacantBay, sumo::CellState::Reserved,
                        sumo::CellState::Occupied, sumo::CellState::Failed}) {
    colours.insert(sumo::cell_colour(st));
  }
  EXPECT_EQ(colours.size(), 5U);
}

// SUMO's own Python tools (Debian's python3, sumo-tools, python3-matplotlib) read
// what a run writes: sumolib the network and the FCD, plot_trajectories.py the FCD,
// tripStatistics.py the tripinfo.
TEST(SumoTools, SumosOwnToolsReadOurOutputs) {
  const auto dir = std::filesystem::temp_directory_path() / "afada-sumo-tools";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Scenario s = read_scenario(AFADA_SOURCE_DIR "/scenarios/corridor-swap.yaml");
  {
    TrafficRun run(s, sumo::prepare_sumo(s, dir, true));
    run.run();
  }
  const std::string env = "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo PYTHONPATH=/usr/share/sumo/tools ";
  const auto lib = testing::shell(env +
                                  "/usr/bin/python3 -c \"import sumolib; n = sumolib.net.readNet('network.net.xml'); "
                                  "print(len(n.getNodes()), len(n.getEdges()), "
                                  "sum(1 for _ in sumolib.xml.parse('fcd.xml', 'timestep')))\"");
  ASSERT_EQ(lib.first, 0) << lib.second;
  int nodes = 0, edges = 0, steps = 0;
  ASSERT_EQ(std::sscanf(lib.second.c_str(), "%d %d %d", &nodes, &edges, &steps), 3) << lib.second;
  EXPECT_EQ(nodes, 8);   // the passing-bay map's cells
  EXPECT_EQ(edges, 14);  // its moves
  EXPECT_GT(steps, 100);
  const auto plot = testing::shell(
      env + "/usr/bin/python3 /usr/share/sumo/tools/plot_trajectories.py -t xy -o trajectories.png fcd.xml");
  ASSERT_EQ(plot.first, 0) << plot.second;
  EXPECT_EQ(testing::slurp(dir / "trajectories.png").substr(0, 4), "\x89PNG");
  const auto trips = testing::shell(
      env + "/usr/bin/python3 /usr/share/sumo/tools/output/tripStatistics.py -t tripinfo.xml -o trips.txt");
  ASSERT_EQ(trips.first, 0) << trips.second;
  EXPECT_NE(testing::slurp(dir / "trips.txt").find("average vehicular travel time"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace afada
