// A run's record (experiments/run_record.hpp): which runs get the parking section
// and the occupancy files, however their vehicles are given, and that the files
// reserved are the files written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_fixture.hpp"
#include "experiments/run_record.hpp"
#include "parking/parking_report.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;

Scenario shipped(const std::string& name) { return read_scenario(fs::path(AFADA_SOURCE_DIR) / "scenarios" / name); }

// The README's quick-start demo gives its cars one by one (`vehicles:` with `park:`),
// not as a lot's demand: its record has the parking figures all the same.
TEST(RunRecord, CarsGivenOneByOneThatParkGetTheParkingSection) {
  const Scenario s = shipped("parking-demo-4x4.yaml");
  ASSERT_FALSE(s.parking.has_value());
  EXPECT_TRUE(is_parking_run(s));
  TrafficRun run(s);
  run.run();
  const RunRecord r = run_record(run, {});
  ASSERT_TRUE(r.parking);
  ASSERT_TRUE(r.metrics.contains("parking"));
  const nlohmann::ordered_json& p = r.metrics["parking"];
  EXPECT_EQ(p, parking::parking_metrics(run));
  EXPECT_EQ(p["bays"].get<std::size_t>(), 8U);
  EXPECT_EQ(p["arrivals"].get<std::size_t>(), 10U);
  EXPECT_TRUE(p["balance_holds"].get<bool>());
  EXPECT_GT(p["served"].get<std::size_t>(), 0U);
  EXPECT_GT(p["throughput_per_h"]["served"].get<double>(), 0.0);
  EXPECT_NE(run_summary(run, {}, r).find("  parking: 10 arrivals"), std::string::npos) << run_summary(run, {}, r);
}

TEST(RunRecord, ALotsDemandIsAParkingRunAndRoundTripsAreNot) {
  EXPECT_TRUE(is_parking_run(shipped("parking-comb-48.yaml")));
  const Scenario s = shipped("corridor-swap.yaml");
  EXPECT_FALSE(is_parking_run(s));
  TrafficRun run(s);
  run.run();
  const RunRecord r = run_record(run, {});
  EXPECT_FALSE(r.parking);
  EXPECT_FALSE(r.metrics.contains("parking"));
  EXPECT_EQ(run_summary(run, {}, r).find("parking:"), std::string::npos);
}

class RunRecordFiles : public testing::CliTest {};

// What reserve_run_record reserves, add_run_record fills: the occupancy files only
// for a parking run, and nothing else.
TEST_F(RunRecordFiles, TheFilesReservedAreTheFilesWritten) {
  for (const char* name : {"parking-demo-4x4.yaml", "corridor-swap.yaml"}) {
    const Scenario s = shipped(name);
    const fs::path dir = dir_ / fs::path(name).stem();
    fs::create_directories(dir);
    OutputFiles out;
    reserve_run_record(out, dir, s, "--out");
    TrafficRun run(s);
    run.run();
    const RunRecord r = run_record(run, {});
    add_run_record(out, dir, run, r);
    out.commit();
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, r.parking ? 4U : 2U) << name;
    EXPECT_EQ(fs::exists(dir / "occupancy.csv"), r.parking) << name;
    EXPECT_EQ(fs::exists(dir / "occupancy.svg"), r.parking) << name;
    EXPECT_EQ(testing::slurp(dir / "metrics.json"), r.metrics.dump(2) + "\n") << name;
  }
}

}  // namespace
}  // namespace afada
