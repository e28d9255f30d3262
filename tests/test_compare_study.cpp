// parking/compare_study.hpp: the afada rows' scenarios, built typed, are the
// scenarios the `parking:` section of a YAML file gives for the same options; and
// the options are refused by their own names before any run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "parking/compare_study.hpp"

namespace afada::parking {
namespace {

namespace fs = std::filesystem;

const fs::path kLot = fs::path(AFADA_SOURCE_DIR) / "parking" / "lot-50.map";

// The scenario file a user would write for the same row.
Scenario from_yaml(const CompareParams& p, double end_s, bool multi) {
  const fs::path lot = fs::absolute(p.demand.lot_file);
  std::string y = fmt::format("name: compare-{}\nmap: '{}'\nseed: {}\nduration_s: {}\n", multi ? "multi" : "single",
                              lot.string(), p.demand.seed, end_s + p.drain_s);
  y += fmt::format("protocol: {{reservation: {}, tie_break: {}}}\n", multi ? "multi" : "single", p.rule);
  y += fmt::format("parking: {{search: gradient, dwell: '{}', entry_choice: {}, exit_choice: {}, ", p.demand.dwell,
                   p.demand.entry_choice, p.fixed_exits ? p.demand.exit_choice : std::string("any"));
  y += p.demand.routes_file.empty()
           ? fmt::format("rate_per_h: {}, duration_s: {}}}\n", p.demand.rate_per_h, p.demand.hours * 3600.0)
           : fmt::format("routes: '{}'}}\n", fs::absolute(p.demand.routes_file).string());
  Scenario s = parse_scenario(y, "compare.yaml", lot.parent_path());
  s.backend = parse_backend(p.backend, "--backend");
  return s;
}

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.map_file, b.map_file);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.backend, b.backend);
  EXPECT_EQ(a.duration_s, b.duration_s);
  const ReservationParams &ra = a.network.reservation, &rb = b.network.reservation;
  EXPECT_EQ(ra.horizon, rb.horizon);
  EXPECT_EQ(ra.tie_break, rb.tie_break);
  EXPECT_EQ(ra.book_bays, rb.book_bays);
  EXPECT_EQ(ra.timing.move_time_max_s, rb.timing.move_time_max_s);
  EXPECT_EQ(a.vehicle.ranked, b.vehicle.ranked);
  EXPECT_EQ(a.network.seed, b.network.seed);
  ASSERT_TRUE(a.parking && b.parking);
  EXPECT_EQ(a.parking->any_exit, b.parking->any_exit);
  EXPECT_EQ(a.parking->routes, b.parking->routes);
  EXPECT_EQ(dwell_text(a.parking->demand.dwell), dwell_text(b.parking->demand.dwell));
  EXPECT_EQ(a.parking->demand.rate_per_h, b.parking->demand.rate_per_h);
  EXPECT_EQ(a.parking->demand.duration_s, b.parking->demand.duration_s);
  EXPECT_EQ(a.parking->demand.entry_choice, b.parking->demand.entry_choice);
  EXPECT_EQ(a.parking->demand.exit_choice, b.parking->demand.exit_choice);
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    const VehicleSpec &u = a.vehicles[i], &v = b.vehicles[i];
    EXPECT_EQ(u.name, v.name);
    EXPECT_EQ(u.start, v.start) << u.name;
    EXPECT_EQ(u.destinations, v.destinations) << u.name;
    EXPECT_EQ(u.enter_s, v.enter_s) << u.name;
    EXPECT_EQ(u.dwell_s, v.dwell_s) << u.name;
    EXPECT_EQ(u.park, v.park) << u.name;
    EXPECT_EQ(u.any_one, v.any_one) << u.name;
    EXPECT_EQ(u.leave_at_end, v.leave_at_end) << u.name;
    EXPECT_EQ(u.from_outside, v.from_outside) << u.name;
  }
}

class CompareScenarios : public testing::CliTest {};

TEST_F(CompareScenarios, TypedRowsAreTheScenariosItsYamlWouldGive) {
  CompareParams p;
  p.demand.lot_file = kLot.string();
  p.demand.rate_per_h = 150;
  p.demand.rate_given = true;
  p.demand.hours = 0.5;
  p.demand.dwell = "exp:600";
  p.demand.seed = 7;
  p.drain_s = 1800;
  p.backend = "grid";
  for (const bool fixed : {false, true}) {
    p.fixed_exits = fixed;
    p.demand.exit_choice = "nearest";  // the native run's; the afada rows' own only with fixed exits
    p.demand.entry_choice = fixed ? "round-robin" : "uniform";
    p.rule = fixed ? "priority" : default_afada_rule();
    const ComparePlan plan = plan_compare(p);
    ASSERT_EQ(plan.afada.size(), 2U);
    for (const bool multi : {false, true}) {
      SCOPED_TRACE(fmt::format("fixed exits {}, multi {}", fixed, multi));
      expect_same(plan.afada[multi ? 1 : 0], from_yaml(p, plan.demand.end_s, multi));
    }
  }
  // From a route file.
  p.demand.routes_file = write("f.rou.xml", "<routes><flow id=\"f\" begin=\"0\" end=\"300\" period=\"20\"/></routes>");
  p.demand.rate_given = false;
  p.fixed_exits = false;
  const ComparePlan plan = plan_compare(p);
  expect_same(plan.afada[0], from_yaml(p, plan.demand.end_s, false));
}

TEST(CompareStudy, OptionsAreRefusedByName) {
  CompareParams p;
  p.demand.lot_file = kLot.string();
  p.demand.rate_per_h = 60;
  p.demand.rate_given = true;
  p.drain_s = -1;
  try {
    (void)plan_compare(p);
    ADD_FAILURE() << "a negative drain was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--drain -1"), std::string::npos) << e.what();
  }
  p.drain_s = 0;
  p.demand.rate_given = false;
  EXPECT_THROW((void)plan_compare(p), InputError);  // no --rate nor --routes
}

}  // namespace
}  // namespace afada::parking
