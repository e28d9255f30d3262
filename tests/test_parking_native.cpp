// The SUMO-native parking baseline (parking/sumo_native.hpp): the lot as SUMO
// parking areas and rerouters, checked against the map by a BFS of the test's own;
// small lots with ~20 vehicles through the `sumo` program, whose files load without
// errors and whose outputs add up: every arrival served, queued or inside at the
// end, and no bay ever holding two vehicles (read from the stop-output here, not
// through the code under test). Also the same seed giving the same run, and
// `afada parking native` as a user runs it.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "parking/sumo_native.hpp"
#include "sumo_files/sumo_network.hpp"
#include "xml_lines.hpp"

namespace afada::parking {
namespace {

namespace fs = std::filesystem;
using testing::attribute;
using testing::CliResult;
using testing::elements;
using testing::slurp;

const fs::path kParkingDir = fs::path(AFADA_SOURCE_DIR) / "parking";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Moves from `from` to `to` (-1: none) by the map's move rule, a bay entered and left
// only through `bay_from[bay]` when given: the test's own BFS.
int moves_between(const GridMap& m, Position from, Position to, const std::map<Position, Position>& bay_from = {}) {
  const auto allowed = [&](Position a, Position b, Direction dir) {
    if (!m.has_cell(a) || !m.has_cell(b) || !GridMap::move_allowed(m.at(a), m.at(b), dir)) return false;
    if (bay_from.count(a) && bay_from.at(a) != b) return false;
    return !bay_from.count(b) || bay_from.at(b) == a;
  };
  std::map<Position, int> d{{from, 0}};
  std::deque<Position> q{from};
  while (!q.empty()) {
    const Position p = q.front();
    q.pop_front();
    if (p == to) return d[p];
    for (Direction dir : kDirections) {
      const Position n = step(p, dir);
      if (allowed(p, n, dir) && !d.count(n)) {
        d[n] = d[p] + 1;
        q.push_back(n);
      }
    }
  }
  return -1;
}

NativeParams with_alternatives(int k) {
  NativeParams p;
  p.alternatives = k;
  return p;
}

void expect_search_lists_nearest_first(const GridMap& map, const NativeLot& lot, std::size_t k) {
  std::map<Position, Position> bay_from;
  for (const NativeBay& b : lot.bays) bay_from[b.cell] = b.from;
  ASSERT_FALSE(lot.search.empty());
  for (const NativeSearch& s : lot.search) {
    ASSERT_LE(s.bays.size(), k);
    ASSERT_FALSE(s.bays.empty()) << to_string(s.cell);
    int last = 0;
    for (int b : s.bays) {
      const int d = moves_between(map, s.cell, lot.bays[static_cast<std::size_t>(b)].cell, bay_from);
      ASSERT_GE(d, last) << to_string(s.cell);
      last = d;
    }
    // Nothing nearer was left out.
    for (const NativeBay& b : lot.bays) {
      const int d = moves_between(map, s.cell, b.cell, bay_from);
      if (d < 0 || d >= last) continue;
      bool listed = false;
      for (int a : s.bays) listed = listed || lot.bays[static_cast<std::size_t>(a)].cell == b.cell;
      EXPECT_TRUE(listed) << to_string(s.cell) << " " << to_string(b.cell);
    }
    // The rerouter sits on every edge into the cell.
    for (const Position from : s.from) EXPECT_EQ(moves_between(map, from, s.cell, bay_from), 1);
  }
}

TEST(NativeLot, AParkingAreaPerBayOnAnEdgeIntoItAndTheNearestBaysPerCell) {
  const GridMap map = GridMap::read(kParkingDir / "demo-4x4.map");
  const NativeLot lot = native_lot(map, "demo-4x4.map", with_alternatives(3));
  ASSERT_EQ(lot.bays.size(), 8U);
  std::set<Position> bays;
  for (const NativeBay& b : lot.bays) {
    EXPECT_EQ(map.at(b.cell).kind, CellKind::Bay);
    EXPECT_NE(map.at(b.from).kind, CellKind::Bay);
    EXPECT_EQ(moves_between(map, b.from, b.cell), 1) << to_string(b.cell);
    bays.insert(b.cell);
  }
  EXPECT_EQ(bays.size(), 8U);
  EXPECT_TRUE(lot.dropped_edges.empty());  // every bay of the demo has one aisle neighbour
  // Bay (0,3) lies beside the entry (1,3): nearest to it.
  EXPECT_EQ(lot.bays[static_cast<std::size_t>(lot.nearest_to_entry.at(0))].cell, (Position{0, 3}));
  expect_search_lists_nearest_first(map, lot, 3);
}

TEST(NativeLot, BaysAreEnteredAndLeftByOneCellUnlessThroughBays) {
  const GridMap map = GridMap::read(kParkingDir / "lot-50.map");
  const NativeLot lot = native_lot(map, "lot-50.map", with_alternatives(25));
  ASSERT_EQ(lot.bays.size(), 54U);
  std::size_t extra = 0;  // moves into or out of a bay other than through its parking cell
  for (const NativeBay& b : lot.bays) {
    // The parking cell is the first neighbour in reading order that can enter the bay.
    std::optional<Position> first;
    for (const Position n : {step(b.cell, Direction::North), step(b.cell, Direction::West),
                             step(b.cell, Direction::East), step(b.cell, Direction::South)}) {
      const Direction into = n.y < b.cell.y   ? Direction::South
                             : n.x < b.cell.x ? Direction::East
                             : n.x > b.cell.x ? Direction::West
                                              : Direction::North;
      if (!map.has_cell(n) || !map.can_move(n, into)) continue;
      if (!first) first = n;
      if (n != b.from) {
        extra += 1 + (map.can_move(b.cell, opposite(into)) ? 1 : 0);
        EXPECT_TRUE(lot.dropped_edges.count(sumo::edge_id(n, b.cell))) << to_string(b.cell);
      }
    }
    EXPECT_EQ(first, b.from) << to_string(b.cell);
  }
  EXPECT_GT(extra, 0U);
  EXPECT_EQ(lot.dropped_edges.size(), extra);
  expect_search_lists_nearest_first(map, lot, 25);
  NativeParams through = with_alternatives(25);
  through.through_bays = true;
  EXPECT_TRUE(native_lot(map, "lot-50.map", through).dropped_edges.empty());
}

TEST(NativeLot, RefusesLotsSumoCannotPark) {
  EXPECT_NE(error_of([] {
              native_lot(GridMap::read(fs::path(AFADA_TEST_DATA_DIR) / "open-4x4.map"), "open", with_alternatives(5));
            }).find("open: the lot has no entry"),
            std::string::npos);
  // A bay behind a one-way cell that nobody reaches.
  const GridMap cut =
      GridMap::parse("type afada\nheight 3\nwidth 3\nmap\nP.@\n@@.\n@..\nentry 2 2\nexit 1 2\n", "cut.map");
  EXPECT_EQ(error_of([&] { native_lot(cut, "cut.map", with_alternatives(5)); }),
            "cut.map: bay (0,0) cannot be reached from entry (2,2)");
  const GridMap walled = GridMap::parse("type afada\nheight 2\nwidth 3\nmap\nP@.\n@..\nentry 2 1\nexit 1 1\n", "w.map");
  EXPECT_EQ(error_of([&] { native_lot(walled, "w.map", with_alternatives(5)); }),
            "w.map: bay (0,0) cannot be entered from any cell");
  const GridMap none = GridMap::parse("type afada\nheight 1\nwidth 3\nmap\n>>v\nentry 0 0\nexit 2 0\n", "none.map");
  EXPECT_NE(error_of([&] { native_lot(none, "none.map", with_alternatives(5)); }).find("the lot has no bay"),
            std::string::npos);
  NativeParams p;
  p.junction_type = "traffic_light";
  EXPECT_NE(error_of([&] { check_native_params(p); }).find("--junctions 'traffic_light'"), std::string::npos);
  p = NativeParams{};
  p.length_m = 9.0;
  EXPECT_NE(error_of([&] { check_native_params(p); }).find("must fit one bay of 8 m"), std::string::npos);
  p = NativeParams{};
  p.alternatives = 0;
  EXPECT_NE(error_of([&] { check_native_params(p); }).find("--alternatives"), std::string::npos);
}

TEST(OverlappingStays, FindsTwoVehiclesInOneBay) {
  std::vector<Stay> stays{{"a", "pa_1", 0, 10}, {"b", "pa_1", 10, 20}, {"c", "pa_2", 5, -1}};
  EXPECT_TRUE(overlapping_stays(stays).empty());  // back to back is fine
  stays.push_back({"d", "pa_1", 15, 30});
  ASSERT_EQ(overlapping_stays(stays).size(), 1U);
  EXPECT_EQ(overlapping_stays(stays)[0].second.vehicle, "d");
  stays.push_back({"e", "pa_2", 100, 110});  // c never left
  EXPECT_EQ(overlapping_stays(stays).size(), 2U);
}

// ---- through sumo ----------------------------------------------------------------------

class NativeRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("afada-native-{}-{}", ::getpid(),
                                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  NativeMetrics run(const std::string& lot, double rate_per_h, double hours, const std::string& dwell,
                    std::uint64_t seed, const fs::path& dir, NativeParams p = {}) {
    const GridMap map = GridMap::read(kParkingDir / lot);
    DemandDef d;
    d.rate_per_h = rate_per_h;
    d.duration_s = hours * 3600.0;
    d.dwell = parse_dwell(dwell);
    d.seed = seed;
    arrivals_ = poisson_arrivals(d, lot_ports(map, lot));
    p.seed = seed;
    return run_native(map, lot, arrivals_, p, {dir, fs::path(lot).stem().string(), "test", d.duration_s});
  }

  // The test's own reading of the stop-output and tripinfo: every served vehicle
  // parked once, in a bay of the lot, after it entered, and no bay held two at once.
  void expect_consistent_outputs(const fs::path& dir, const NativeMetrics& m, const std::string& lot) {
    const GridMap map = GridMap::read(kParkingDir / lot);
    std::set<std::string> areas;
    for (int y = 0; y < map.height(); ++y) {
      for (int x = 0; x < map.width(); ++x) {
        if (map.has_cell({x, y}) && map.at({x, y}).kind == CellKind::Bay)
          areas.insert("pa_" + sumo::junction_id({x, y}));
      }
    }
    std::map<std::string, double> depart;
    for (const std::string& line : elements(slurp(dir / "tripinfo.xml"), "tripinfo")) {
      depart[*attribute(line, "id")] = std::stod(*attribute(line, "depart"));
    }
    std::map<std::string, std::vector<std::pair<double, double>>> by_area;
    std::map<std::string, int> stays_of;
    for (const std::string& line : elements(slurp(dir / "stops.xml"), "stopinfo")) {
      const std::string area = *attribute(line, "parkingArea");
      const std::string id = *attribute(line, "id");
      EXPECT_TRUE(areas.count(area)) << area;
      EXPECT_EQ(*attribute(line, "parking"), "1") << line;
      const double start = std::stod(*attribute(line, "started"));
      const double end = std::stod(*attribute(line, "ended"));
      EXPECT_GE(start, depart.at(id)) << id;
      by_area[area].emplace_back(start, end < 0 ? 1e18 : end);
      ++stays_of[id];
    }
    for (auto& [area, stays] : by_area) {
      std::sort(stays.begin(), stays.end());
      for (std::size_t i = 1; i < stays.size(); ++i) EXPECT_GE(stays[i].first, stays[i - 1].second) << area;
    }
    for (const auto& [id, n] : stays_of) EXPECT_EQ(n, 1) << id;
    EXPECT_EQ(m.bay_overlaps, 0);
    EXPECT_TRUE(m.accounts);
    EXPECT_EQ(m.arrivals, m.served + m.arrived_without_parking + m.inside_at_end + m.queued_at_end);
    EXPECT_EQ(m.sumo_exit_status, 0);
    EXPECT_TRUE(m.problem.empty()) << m.problem;
    const std::string log = slurp(dir / "sumo.log");
    EXPECT_EQ(log.find("Error"), std::string::npos) << log;
  }

  fs::path dir_;
  std::vector<Arrival> arrivals_;
};

TEST_F(NativeRunTest, TwentyVehiclesOnLot50AreAllServed) {
  const NativeMetrics m = run("lot-50.map", 200, 0.1, "uniform:60:300", 11, dir_);
  ASSERT_GE(m.arrivals, 10);
  ASSERT_LE(m.arrivals, 35);
  expect_consistent_outputs(dir_, m, "lot-50.map");
  EXPECT_EQ(m.served, m.arrivals);  // a light load, an hour to drain: everybody parks and leaves
  EXPECT_EQ(m.inside_at_end + m.queued_at_end + m.arrived_without_parking, 0);
  EXPECT_EQ(m.search_s.n, static_cast<std::size_t>(m.arrivals));
  EXPECT_EQ(m.exit_s.n, static_cast<std::size_t>(m.arrivals));
  EXPECT_GT(m.search_s.mean, 0.0);
  EXPECT_LE(m.max_parked, 54);
  EXPECT_EQ(m.teleports, 0);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.sumo_warnings, 0) << slurp(dir_ / "sumo.log");
  // The files are SUMO's: they load again, alone, without errors or warnings.
  const auto [status, output] =
      testing::shell(fmt::format("cd '{}' && SUMO_HOME=/usr/share/sumo sumo -c native.sumocfg --end 60 "
                                 "--tripinfo-output /dev/null --summary-output /dev/null --stop-output /dev/null "
                                 "--statistic-output /dev/null --collision-output /dev/null",
                                 dir_.string()));
  EXPECT_EQ(status, 0) << output;
  EXPECT_EQ(output.find("Error"), std::string::npos) << output;
  EXPECT_EQ(output.find("Warning"), std::string::npos) << output;
  // metrics.json and timeline.csv are there and say the same.
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "metrics.json"));
  EXPECT_EQ(j["counts"]["served"], m.served);
  EXPECT_EQ(j["params"]["seed"], 11);
  EXPECT_EQ(j["params"]["junction_type"], "priority");
  EXPECT_EQ(slurp(dir_ / "timeline.csv").rfind("t_s,parked,waiting_to_enter,in_lot\n0,0,", 0), 0U);
  for (const char* f : {"lot-50.net.xml", "native.add.xml", "native.rou.xml", "arrivals.csv", "collisions.xml"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
}

TEST_F(NativeRunTest, TheDemoFillsUpAndVehiclesQueueAtTheEntry) {
  // 8 bays, 40 an hour staying 20 minutes: the lot fills; nobody shares a bay.
  NativeParams p;
  p.drain_s = 0.0;
  const NativeMetrics m = run("demo-4x4.map", 40, 0.6, "fixed:1200", 3, dir_, p);
  expect_consistent_outputs(dir_, m, "demo-4x4.map");
  EXPECT_EQ(m.max_parked, 8);
  EXPECT_GT(m.parked_at_end + m.inside_at_end + m.queued_at_end, 0);
}

// --until gives a fixed horizon: SUMO stops there, with vehicles still in the lot;
// a horizon before the demand ends is refused (the metrics count its whole window).
TEST_F(NativeRunTest, UntilStopsTheRunAtAFixedTime) {
  NativeParams p;
  p.until_s = 600.0;
  const NativeMetrics m = run("demo-4x4.map", 40, 0.1, "fixed:1200", 3, dir_, p);
  EXPECT_LE(m.end_s, 600.0);
  EXPECT_GT(m.end_s, 590.0);
  EXPECT_GT(m.parked_at_end, 0);
  EXPECT_THROW(run("demo-4x4.map", 40, 0.6, "fixed:1200", 3, dir_ / "early", p), InputError);
  p.until_s = -1.0;
  EXPECT_THROW(check_native_params(p), InputError);
}

// --fcd-every: SUMO's own fcd.xml at that period (none without it), so that a
// benchmark can give afada's run and this one the same outputs.
TEST_F(NativeRunTest, FcdEveryWritesSumosFcdAtThatPeriod) {
  NativeParams p;
  p.until_s = 600.0;
  p.fcd_period_s = 60.0;
  run("demo-4x4.map", 40, 0.1, "fixed:1200", 3, dir_, p);
  std::vector<double> times;
  for (const std::string& line : elements(slurp(dir_ / "fcd.xml"), "timestep")) {
    times.push_back(std::stod(*attribute(line, "time")));
  }
  ASSERT_GE(times.size(), 9U);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_DOUBLE_EQ(times[i], 60.0 * static_cast<double>(i));
  EXPECT_NE(slurp(dir_ / "fcd.xml").find("<vehicle "), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "metrics.json"))["params"]["fcd_every_s"], 60.0);
  p.fcd_period_s = 0.0;
  run("demo-4x4.map", 40, 0.1, "fixed:1200", 3, dir_ / "none", p);
  EXPECT_FALSE(fs::exists(dir_ / "none" / "fcd.xml"));
  p.fcd_period_s = -1.0;
  EXPECT_THROW(check_native_params(p), InputError);
}

TEST_F(NativeRunTest, OneSeedGivesTheSameRun) {
  const auto body = [](const std::string& xml, const std::string& tag) {
    std::string out;
    for (const std::string& line : elements(xml, tag)) out += line + "\n";
    return out;
  };
  NativeParams p;
  p.target = InitialTarget::Nearest;
  const NativeMetrics a = run("lot-50.map", 300, 0.1, "exp:300", 5, dir_ / "a", p);
  const NativeMetrics b = run("lot-50.map", 300, 0.1, "exp:300", 5, dir_ / "b", p);
  EXPECT_EQ(body(slurp(dir_ / "a" / "tripinfo.xml"), "tripinfo"), body(slurp(dir_ / "b" / "tripinfo.xml"), "tripinfo"));
  EXPECT_EQ(body(slurp(dir_ / "a" / "stops.xml"), "stopinfo"), body(slurp(dir_ / "b" / "stops.xml"), "stopinfo"));
  EXPECT_EQ(a.search_s.mean, b.search_s.mean);
  EXPECT_EQ(slurp(dir_ / "a" / "native.rou.xml"), slurp(dir_ / "b" / "native.rou.xml"));
  expect_consistent_outputs(dir_ / "a", a, "lot-50.map");
}

// ---- the command line ----------------------------------------------------------------------

class NativeCli : public testing::CliTest {};

TEST_F(NativeCli, RunsALotAndReports) {
  const std::string out = (dir_ / "run").string();
  const CliResult r = afada(fmt::format("parking native {} --rate 120 --hours 0.15 --dwell fixed:120 --seed 2 --out {}",
                                        (kParkingDir / "lot-50.map").string(), out));
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_NE(r.out.find("time to find a bay"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(fs::path(out) / "metrics.json"));
  EXPECT_EQ(j["counts"]["accounts"], true);
  EXPECT_EQ(j["checks"]["bay_overlaps"], 0);
  EXPECT_EQ(j["demand"]["source"], "Poisson 120/h for 0.15 h, dwell fixed:120, entries uniform, exits uniform, seed 2");
}

TEST_F(NativeCli, BadLotOrParameterExitsTwoAndWritesNothing) {
  const std::string out = (dir_ / "run").string();
  const std::string lot50 = (kParkingDir / "lot-50.map").string();
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {fs::path(AFADA_TEST_DATA_DIR).append("open-4x4.map").string() + " --rate 10", "the lot has no entry"},
           {lot50 + " --rate 10 --junctions traffic_light", "--junctions 'traffic_light'"},
           {lot50 + " --rate 10 --target first", "--target: 'first': expected random or nearest"},
           {lot50 + " --rate 10 --alternatives 0", "--alternatives: must be >= 1"},
           {lot50 + " --rate 10 --fcd-every -5", "--fcd-every: must be >= 0 seconds"},
           {lot50 + " --rate 10 --dwell exp:0", "--dwell: 'exp:0'"},
           {lot50 + " --hours 2", "--rate: required"},
       }) {
    const CliResult r = afada(fmt::format("parking native {} --out {}", args, out));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output();
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace afada::parking
