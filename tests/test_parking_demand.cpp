// Parking demand (sim/demand.hpp): one seed gives one list and another seed
// another; Poisson arrivals at the asked rate and dwell distributions with the
// asked means, within three standard errors over large samples; SUMO route files
// read as SUMO 1.15 reads them (flows compared with what `sumo` itself departs);
// every bad spec and file refused with its field or line; `afada parking demand`
// as a user runs it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "sim/demand.hpp"
#include "xml_lines.hpp"

namespace afada::parking {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::slurp;

const fs::path kParkingDir = fs::path(AFADA_SOURCE_DIR) / "parking";

LotPorts ports_of(const std::string& lot) { return lot_ports(GridMap::read(kParkingDir / lot), lot); }

// The message of the InputError that `f` throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// ---- dwell specs -----------------------------------------------------------------

TEST(Dwell, ParsesEveryFormAndWritesItBack) {
  for (const std::string text : {"fixed:600", "exp:1800", "uniform:600:3600", "lognormal:1800:0.5"}) {
    EXPECT_EQ(dwell_text(parse_dwell(text)), text);
  }
  EXPECT_EQ(parse_dwell("exponential:90").kind, DwellKind::Exponential);
  const DwellSpec u = parse_dwell("uniform:10:30");
  EXPECT_DOUBLE_EQ(u.min_s, 10.0);
  EXPECT_DOUBLE_EQ(u.max_s, 30.0);
  EXPECT_DOUBLE_EQ(dwell_mean_s(u), 20.0);
  EXPECT_DOUBLE_EQ(parse_dwell("lognormal:1800:0.5").sigma, 0.5);
}

TEST(Dwell, RefusesBadSpecsNamingTheField) {
  const auto err = [](const std::string& text) { return error_of([&] { parse_dwell(text, "--dwell"); }); };
  EXPECT_NE(err("").find("no distribution named"), std::string::npos) << err("");
  EXPECT_NE(err("gauss:5").find("unknown distribution 'gauss'"), std::string::npos);
  EXPECT_NE(err("exp:abc").find("field 2 'abc' is not a number"), std::string::npos) << err("exp:abc");
  EXPECT_NE(err("uniform:600").find("uniform takes 2 values (uniform:MIN:MAX), got 1"), std::string::npos);
  EXPECT_NE(err("uniform:600:x").find("field 3 'x'"), std::string::npos);
  EXPECT_NE(err("uniform:600:100").find("field 3: MAX must be >= MIN"), std::string::npos);
  EXPECT_NE(err("exp:0").find("field 2: the mean must be > 0"), std::string::npos);
  EXPECT_NE(err("exp:-5").find("mean must be > 0"), std::string::npos);
  EXPECT_NE(err("fixed:-1").find("must be >= 0"), std::string::npos);
  EXPECT_NE(err("lognormal:1800:0").find("field 3: SIGMA"), std::string::npos);
  EXPECT_NE(err("exp:1:2").find("exp takes 1 value"), std::string::npos);
  EXPECT_NE(err("exp:inf").find("field 2"), std::string::npos);
  // Every message starts with the option and lists the accepted forms.
  EXPECT_EQ(err("gauss:5").rfind("--dwell: 'gauss:5': ", 0), 0U) << err("gauss:5");
  EXPECT_NE(err("gauss:5").find("uniform:MIN:MAX"), std::string::npos);
}

// The sample mean of n draws against the distribution's mean, within 3 standard errors.
void expect_mean(const std::string& spec, double sd) {
  constexpr int kN = 200'000;
  const DwellSpec d = parse_dwell(spec);
  Rng rng(7);
  std::vector<double> v;
  for (int i = 0; i < kN; ++i) v.push_back(draw_dwell_s(d, rng));
  const double se = sd / std::sqrt(double{kN});
  EXPECT_NEAR(mean_of(v), dwell_mean_s(d), 3.0 * se + 1e-3) << spec;  // 1 ms: the draws are rounded to ms
  for (double x : v) ASSERT_GE(x, 0.0) << spec;
}

TEST(Dwell, DrawsHaveTheirDistributionsMeans) {
  expect_mean("exp:1800", 1800.0);
  expect_mean("uniform:600:3600", 3000.0 / std::sqrt(12.0));
  expect_mean("lognormal:1800:0.5", 1800.0 * std::sqrt(std::exp(0.25) - 1.0));
  expect_mean("lognormal:600:1.2", 600.0 * std::sqrt(std::exp(1.44) - 1.0));
  Rng rng(1);
  EXPECT_DOUBLE_EQ(draw_dwell_s(parse_dwell("fixed:600"), rng), 600.0);
  // Lognormal: ln(dwell) has standard deviation sigma.
  std::vector<double> logs;
  for (int i = 0; i < 100'000; ++i) logs.push_back(std::log(draw_dwell_s(parse_dwell("lognormal:1800:0.5"), rng)));
  double var = 0.0;
  const double m = mean_of(logs);
  for (double x : logs) var += (x - m) * (x - m);
  EXPECT_NEAR(std::sqrt(var / static_cast<double>(logs.size())), 0.5, 0.01);
  EXPECT_NEAR(m, std::log(1800.0) - 0.125, 0.01);
  // Uniform stays within its bounds.
  for (int i = 0; i < 10'000; ++i) {
    const double x = draw_dwell_s(parse_dwell("uniform:600:3600"), rng);
    ASSERT_GE(x, 600.0);
    ASSERT_LE(x, 3600.0);
  }
}

// ---- Poisson arrivals --------------------------------------------------------------

DemandDef def_of(double rate_per_h, double hours, const std::string& dwell, std::uint64_t seed) {
  DemandDef d;
  d.rate_per_h = rate_per_h;
  d.duration_s = hours * 3600.0;
  d.dwell = parse_dwell(dwell);
  d.seed = seed;
  return d;
}

bool same(const std::vector<Arrival>& a, const std::vector<Arrival>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].t_s != b[i].t_s || a[i].entry != b[i].entry || a[i].exit != b[i].exit ||
        a[i].dwell_s != b[i].dwell_s) {
      return false;
    }
  }
  return true;
}

TEST(PoissonArrivals, OneSeedOneListAnotherSeedAnother) {
  const LotPorts ports = ports_of("lot-200.map");
  const auto a = poisson_arrivals(def_of(364, 2, "exp:1800", 5), ports);
  EXPECT_TRUE(same(a, poisson_arrivals(def_of(364, 2, "exp:1800", 5), ports)));
  EXPECT_FALSE(same(a, poisson_arrivals(def_of(364, 2, "exp:1800", 6), ports)));
  // Golden values: the generator and its streams must not drift unnoticed.
  ASSERT_EQ(a.size(), 687U);
  const auto row = [&](std::size_t i) {
    return fmt::format("{} {:.3f} {} {} {:.3f}", a[i].id, a[i].t_s, a[i].entry, a[i].exit, a[i].dwell_s);
  };
  EXPECT_EQ(row(0), "v0 5.172 1 0 857.607");
  EXPECT_EQ(row(1), "v1 10.109 1 1 2044.483");
  // The streams are separate: another dwell law keeps the times, entries and exits.
  const auto b = poisson_arrivals(def_of(364, 2, "uniform:60:120", 5), ports);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_s, b[i].t_s);
    EXPECT_EQ(a[i].entry, b[i].entry);
    EXPECT_EQ(a[i].exit, b[i].exit);
    EXPECT_GE(b[i].dwell_s, 60.0);
  }
}

TEST(PoissonArrivals, RateWithinThreeStandardErrorsOverTenThousand) {
  // 3,600 an hour for 10,000 s: about 10,000 arrivals, mean headway 1 s.
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    const auto a = poisson_arrivals(def_of(3600, 10000.0 / 3600.0, "fixed:10", seed), ports_of("lot-50.map"));
    const double n = static_cast<double>(a.size());
    EXPECT_NEAR(n, 10000.0, 3.0 * std::sqrt(10000.0)) << seed;
    std::vector<double> gaps{a[0].t_s};
    for (std::size_t i = 1; i < a.size(); ++i) gaps.push_back(a[i].t_s - a[i - 1].t_s);
    const double m = mean_of(gaps);
    EXPECT_NEAR(m, 1.0, 3.0 * 1.0 / std::sqrt(n)) << seed;
    // Exponential headways: standard deviation equal to the mean.
    double var = 0.0;
    for (double g : gaps) var += (g - m) * (g - m);
    EXPECT_NEAR(std::sqrt(var / n), 1.0, 0.05) << seed;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_GE(gaps[i], 0.0);
      ASSERT_LT(a[i].t_s, 10000.0);
      ASSERT_NEAR(a[i].t_s * 1000.0, std::round(a[i].t_s * 1000.0), 1e-6);  // whole ms
      ASSERT_EQ(a[i].id, fmt::format("v{}", i));
    }
  }
}

TEST(PoissonArrivals, EntriesAndExitsAsChosen) {
  const LotPorts ports = ports_of("lot-1000.map");  // 4 entries, 4 exits
  ASSERT_EQ(ports.entries.size(), 4U);
  DemandDef d = def_of(2000, 2, "exp:600", 3);
  d.entry_choice = EntryChoice::RoundRobin;
  d.exit_choice = ExitChoice::Nearest;
  const auto a = poisson_arrivals(d, ports);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].entry, static_cast<int>(i % 4));
    // Nearest by Manhattan distance, checked here against every exit.
    const Position e = ports.entries[static_cast<std::size_t>(a[i].entry)];
    const Position x = ports.exits[static_cast<std::size_t>(a[i].exit)];
    for (const Position other : ports.exits) {
      ASSERT_LE(std::abs(x.x - e.x) + std::abs(x.y - e.y), std::abs(other.x - e.x) + std::abs(other.y - e.y));
    }
  }
  d.entry_choice = EntryChoice::Uniform;
  d.exit_choice = ExitChoice::Uniform;
  std::map<int, int> entries, exits;
  const auto u = poisson_arrivals(d, ports);
  for (const Arrival& x : u) ++entries[x.entry], ++exits[x.exit];
  const double n = static_cast<double>(u.size());
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(entries[i], n / 4, 4.0 * std::sqrt(n * 0.25 * 0.75)) << i;
    EXPECT_NEAR(exits[i], n / 4, 4.0 * std::sqrt(n * 0.25 * 0.75)) << i;
  }
  // Reading order is entry1, entry2, ... of the generated lot.
  const GridMap map = GridMap::read(kParkingDir / "lot-1000.map");
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(map.named(fmt::format("entry{}", i + 1)), ports.entries[i]);
}

TEST(PoissonArrivals, RefusesRatesThatMakeNoDemand) {
  const LotPorts ports = ports_of("lot-50.map");
  EXPECT_NE(error_of([&] { poisson_arrivals(def_of(0, 1, "exp:60", 1), ports); }).find("--rate"), std::string::npos);
  EXPECT_NE(error_of([&] { poisson_arrivals(def_of(10, 0, "exp:60", 1), ports); }).find("--hours"), std::string::npos);
  EXPECT_NE(error_of([&] { poisson_arrivals(def_of(1e9, 100, "exp:60", 1), ports); }).find("10 million"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              lot_ports(GridMap::read(fs::path(AFADA_TEST_DATA_DIR) / "open-4x4.map"), "open");
            }).find("the lot has no entry"),
            std::string::npos);
}

// ---- SUMO route files ----------------------------------------------------------------

std::vector<Arrival> from_routes(const std::string& body, const std::string& lot = "lot-50.map") {
  return route_file_arrivals("<routes>\n" + body + "</routes>\n", "test.rou.xml", def_of(1, 1, "fixed:77", 1),
                             ports_of(lot));
}

std::vector<double> times_of(const std::vector<Arrival>& a, const std::string& prefix) {
  std::vector<double> t;
  for (const Arrival& x : a) {
    if (x.id.rfind(prefix + ".", 0) == 0) t.push_back(x.t_s);
  }
  return t;
}

TEST(RouteFile, FlowsFollowSumoSemantics) {
  const auto a = from_routes(
      R"x(  <flow id="p" begin="0" end="3600" period="600"/>
  <flow id="h" begin="5" end="3600" vehsPerHour="7"/>
  <flow id="n" begin="10" end="110" number="5"/>
  <flow id="np" begin="20" period="30" number="3"/>
  <flow id="nn" number="2"/>
  <flow id="ph" begin="0" end="1000" perHour="4"/>
)x");
  EXPECT_EQ(times_of(a, "p"), (std::vector<double>{0, 600, 1200, 1800, 2400, 3000}));  // end excluded
  // 3600 / 7 s rounded to SUMO's milliseconds, seven of them before the end.
  std::vector<double> h;
  for (int i = 0; i < 7; ++i) h.push_back((5000 + i * 514286) / 1000.0);
  EXPECT_EQ(times_of(a, "h"), h);
  EXPECT_EQ(times_of(a, "n"), (std::vector<double>{10, 30, 50, 70, 90}));  // (end - begin) / number apart
  EXPECT_EQ(times_of(a, "np"), (std::vector<double>{20, 50, 80}));
  EXPECT_EQ(times_of(a, "nn"), (std::vector<double>{0, 43200}));  // no end: 24 hours
  EXPECT_EQ(times_of(a, "ph"), (std::vector<double>{0, 900}));
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_LE(a[i - 1].t_s, a[i].t_s);
  for (const Arrival& x : a) EXPECT_EQ(x.dwell_s, 77.0);  // no stop: drawn from --dwell
}

TEST(RouteFile, ProbabilityIsABernoulliTrialEverySecond) {
  const auto a = from_routes(R"x(  <flow id="pr" begin="50.5" end="100050.5" probability="0.1"/>
  <flow id="pn" begin="7" probability="0.01" number="3"/>
  <flow id="e" begin="40" end="100040" period="exp(0.05)"/>
)x");
  const auto pr = times_of(a, "pr");
  EXPECT_NEAR(static_cast<double>(pr.size()), 10000.0, 3.0 * std::sqrt(100000 * 0.1 * 0.9));
  std::set<double> distinct(pr.begin(), pr.end());
  EXPECT_EQ(distinct.size(), pr.size());  // at most one a second
  for (double t : pr) {
    ASSERT_EQ(t, std::floor(t));  // whole seconds, from the first one after begin
    ASSERT_GE(t, 51.0);
    ASSERT_LT(t, 100050.5);
  }
  EXPECT_EQ(times_of(a, "pn").size(), 3U);
  const auto e = times_of(a, "e");  // Poisson, 0.05 per second
  EXPECT_NEAR(static_cast<double>(e.size()), 5000.0, 3.0 * std::sqrt(5000.0));
  EXPECT_GT(e.front(), 40.0);
}

TEST(RouteFile, VehiclesTripsEntriesExitsAndStops) {
  const auto a = from_routes(
      R"x(  <route id="r" edges="c7_7-c7_6 c7_6-c7_5 c10_6-c10_7"/>
  <vehicle id="b" depart="1:00:00" route="r"/>
  <trip id="a" depart="12.5" from="c7_7-c7_6" to="c10_6-c10_7">
    <stop parkingArea="pa_c6_6" duration="300" parking="true"/>
    <stop parkingArea="pa_c6_5" duration="900"/>
  </trip>
  <trip id="c" depart="20" fromJunction="c7_7" toJunction="c10_7"/>
  <vehicle id="d" depart="30"><route edges="c7_7-c7_6 c10_6-c10_7"/></vehicle>
  <vehicle id="e" depart="40"/>
)x");
  ASSERT_EQ(a.size(), 5U);
  EXPECT_EQ(a[0].id, "a");
  EXPECT_EQ(a[0].t_s, 12.5);
  EXPECT_EQ(a[0].dwell_s, 300.0);  // the first stop's duration
  EXPECT_EQ(a[1].id, "c");
  EXPECT_EQ(a[1].dwell_s, 77.0);
  EXPECT_EQ(a[3].id, "e");
  EXPECT_EQ(a[4].id, "b");
  EXPECT_EQ(a[4].t_s, 3600.0);
  for (const Arrival& x : a) EXPECT_EQ(x.entry, 0) << x.id;
  // Two entries: the one each vehicle names.
  const auto two = from_routes(R"x(  <trip id="x" depart="1" fromJunction="c13_18" toJunction="c4_18"/>
  <trip id="y" depart="2" fromJunction="c1_18" toJunction="c16_18"/>
)x",
                               "lot-200.map");
  const LotPorts p = ports_of("lot-200.map");
  ASSERT_EQ(two.size(), 2U);
  EXPECT_EQ(p.entries[static_cast<std::size_t>(two[0].entry)], (Position{13, 18}));
  EXPECT_EQ(p.exits[static_cast<std::size_t>(two[0].exit)], (Position{4, 18}));
  EXPECT_EQ(p.entries[static_cast<std::size_t>(two[1].entry)], (Position{1, 18}));
  EXPECT_EQ(p.exits[static_cast<std::size_t>(two[1].exit)], (Position{16, 18}));
}

TEST(RouteFile, RefusesWhatItCannotUseNamingTheLine) {
  const auto err = [](const std::string& body) { return error_of([&] { from_routes(body); }); };
  EXPECT_EQ(err("  <trip id=\"a\" depart=\"5\" fromJunction=\"c1_1\"/>\n"),
            "test.rou.xml:2: trip 'a': fromJunction 'c1_1' is not an entry of the lot (its entries: c7_7)");
  EXPECT_NE(
      err("\n  <vehicle id=\"a\" depart=\"triggered\"/>\n").find("test.rou.xml:3: vehicle 'a': depart=\"triggered\""),
      std::string::npos);
  EXPECT_NE(err("  <vehicle id=\"a\"/>\n").find("test.rou.xml:2: vehicle 'a': no depart attribute"), std::string::npos);
  EXPECT_NE(err("  <vehicle depart=\"3\"/>\n").find(":2: vehicle: no id attribute"), std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" period=\"5\" vehsPerHour=\"3\"/>\n").find(":2: flow 'f': at most one of period"),
            std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" end=\"50\"/>\n").find("needs period, vehsPerHour, probability or number"),
            std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" period=\"5\" end=\"50\" number=\"3\"/>\n").find("at most one of end and number"),
            std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" probability=\"1.5\" end=\"50\"/>\n").find("probability=\"1.5\""), std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" period=\"0\" end=\"50\"/>\n").find("headway must be > 0"), std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" begin=\"50\" end=\"10\" period=\"1\"/>\n").find("end is before begin"),
            std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" period=\"exp(-1)\" end=\"10\"/>\n").find("expected exp(RATE)"), std::string::npos);
  EXPECT_NE(err("  <flow id=\"f\" period=\"0.001\"/>\n").find("more than 10 million departures"), std::string::npos);
  EXPECT_NE(
      err("  <vehicle id=\"a\" depart=\"1\" route=\"nope\"/>\n").find(":2: vehicle 'a': route 'nope' is not defined"),
      std::string::npos);
  EXPECT_NE(err("  <trip id=\"a\" depart=\"1\" to=\"exit\"/>\n").find("to 'exit' is not an edge of an afada network"),
            std::string::npos);
  EXPECT_NE(err("  <trip id=\"a\" depart=\"1\">\n").find("test.rou.xml:3: not well-formed XML"), std::string::npos);
  EXPECT_NE(err("  <vType id=\"t\"/>\n").find("no <vehicle>, <trip> or <flow>"), std::string::npos);
  EXPECT_EQ(err("  <trip id=\"a\" depart=\"1\"/>\n  <flow id=\"a\" period=\"5\" end=\"9\"/>\n"),
            "test.rou.xml:3: flow 'a': the id was used before, on line 2");
}

// The deterministic flows give exactly the departures SUMO 1.15 plans for them
// (tripinfo: depart - departDelay).
TEST(RouteFile, DeterministicFlowsMatchSumoItself) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("afada-demand-sumo-{}", ::getpid());
  fs::create_directories(dir);
  const std::string flows = R"x(<routes>
  <vType id="car" length="3.2" speedDev="0"/>
  <route id="r" edges="c7_7-c7_6 c7_6-c7_5 c7_5-c7_4 c7_4-c7_3 c7_3-c7_2 c7_2-c7_1 c7_1-c8_1 c8_1-c9_1 c9_1-c10_1 c10_1-c10_2 c10_2-c10_3 c10_3-c10_4 c10_4-c10_5 c10_5-c10_6 c10_6-c10_7"/>
  <flow id="p" route="r" type="car" begin="0" end="3600" period="600"/>
  <flow id="h" route="r" type="car" begin="5" end="3600" vehsPerHour="7"/>
  <flow id="n" route="r" type="car" begin="10" end="110" number="5"/>
  <flow id="np" route="r" type="car" begin="20" period="30" number="3"/>
</routes>
)x";
  std::ofstream(dir / "flows.rou.xml") << flows;
  const auto [status, output] = testing::shell(fmt::format(
      "cd '{}' && SUMO_HOME=/usr/share/sumo sumo -n '{}' -r flows.rou.xml --tripinfo-output trips.xml --no-step-log",
      dir.string(), (kParkingDir / "sumo" / "lot-50.net.xml").string()));
  ASSERT_EQ(status, 0) << output;
  std::map<std::string, double> planned;
  for (const std::string& line : testing::elements(slurp(dir / "trips.xml"), "tripinfo")) {
    planned[*testing::attribute(line, "id")] =
        std::stod(*testing::attribute(line, "depart")) - std::stod(*testing::attribute(line, "departDelay"));
  }
  const auto ours = route_file_arrivals(flows, "flows", def_of(1, 1, "fixed:1", 1), ports_of("lot-50.map"));
  ASSERT_EQ(ours.size(), planned.size());
  for (const Arrival& a : ours) {
    ASSERT_TRUE(planned.count(a.id)) << a.id;
    EXPECT_NEAR(a.t_s, planned[a.id], 0.011) << a.id;  // tripinfo has two decimals
  }
  fs::remove_all(dir);
}

TEST(ArrivalsCsv, OneRowPerArrivalWithCells) {
  const LotPorts ports = ports_of("lot-50.map");
  const std::string csv = arrivals_csv({{"v0", 1.5, 0, 0, 60.25}, {"a,\"b\"", 2.0, 0, 0, 1.0}}, ports);
  EXPECT_EQ(csv,
            "id,t_s,entry,exit,dwell_s,entry_cell,exit_cell\n"
            "v0,1.500,0,0,60.250,c7_7,c10_7\n"
            "\"a,\"\"b\"\"\",2.000,0,0,1.000,c7_7,c10_7\n");
}

// ---- the command line ----------------------------------------------------------------

class DemandCli : public testing::CliTest {};

TEST_F(DemandCli, WritesTheArrivalsAsCsv) {
  const std::string lot = (kParkingDir / "lot-200.map").string();
  const std::string out = (dir_ / "a.csv").string();
  const CliResult r =
      afada(fmt::format("parking demand {} --rate 364 --hours 1 --dwell exp:1800 --seed 4 --out {}", lot, out));
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_NE(r.out.find("Poisson 364/h for 1 h, dwell exp:1800, entries uniform, exits uniform, seed 4"),
            std::string::npos)
      << r.out;
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.rfind("id,t_s,entry,exit,dwell_s,entry_cell,exit_cell\nv0,", 0), 0U);
  const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_NEAR(static_cast<double>(rows), 364.0, 3.0 * std::sqrt(364.0));
  // The same command gives the same bytes.
  const std::string again = (dir_ / "b.csv").string();
  ASSERT_EQ(
      afada(fmt::format("parking demand {} --rate 364 --hours 1 --dwell exp:1800 --seed 4 --out {} -q", lot, again))
          .exit_code,
      0);
  EXPECT_EQ(slurp(again), csv);
  // From a route file.
  const std::string routes =
      write("f.rou.xml", "<routes><flow id=\"f\" begin=\"0\" end=\"100\" period=\"10\"/></routes>");
  const CliResult rf = afada(fmt::format("parking demand {} --routes {} --out {} -q", lot, routes, out));
  ASSERT_EQ(rf.exit_code, 0) << rf.output();
  EXPECT_NE(slurp(out).find("\nf.9,90.000,"), std::string::npos) << slurp(out);
}

TEST_F(DemandCli, BadOptionsExitTwoAndWriteNothing) {
  const std::string lot = (kParkingDir / "lot-50.map").string();
  const std::string out = (dir_ / "a.csv").string();
  const auto run = [&](const std::string& args) {
    return afada(fmt::format("parking demand {} {} --out {}", lot, args, out));
  };
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--rate 10 --dwell uniform:5", "--dwell: 'uniform:5': uniform takes 2 values"},
           {"--rate 0", "--rate: must be > 0"},
           {"--dwell exp:60", "--rate: required (or give --routes FILE)"},
           {"--rate 10 --entry-choice first", "--entry-choice: 'first': expected uniform or round-robin"},
           {"--rate 10 --exit-choice far", "--exit-choice: 'far': expected uniform or nearest"},
           {"--rate 10 --routes " + lot, "excludes"},
       }) {
    const CliResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output();
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  const std::string bad = write("bad.rou.xml", "<routes>\n<trip id=\"t\" depart=\"x\"/>\n</routes>\n");
  const CliResult r = afada(fmt::format("parking demand {} --routes {} --out {}", lot, bad, out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.rou.xml:2: trip 't': depart=\"x\""), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace afada::parking
