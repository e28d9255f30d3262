// afada parking compare: one lot and one demand through afada (single- and
// multi-step), SUMO's own parking, and the entry-capacity bound, in one table.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace afada {
namespace {

class ParkingCompare : public testing::CliTest {};

TEST_F(ParkingCompare, FourRowsFromOneDemand) {
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
  const auto out = dir_ / "cmp";
  const auto r = afada("parking compare " + lot + " --rate 60 --hours 0.25 --dwell fixed:300 --drain 900 " +
                       "--backend grid -q --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto j = nlohmann::json::parse(testing::slurp(out / "compare.json"));
  ASSERT_EQ(j["rows"].size(), 4U);
  EXPECT_EQ(j["rows"][0]["method"], "afada single-step");
  EXPECT_EQ(j["rows"][1]["method"], "afada multi-step");
  EXPECT_EQ(j["rows"][2]["method"], "SUMO native");
  // The same arrivals everywhere, and everyone served with the lot far from full.
  const std::size_t arrivals = j["rows"][0]["arrivals"];
  EXPECT_GT(arrivals, 5U);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(j["rows"][k]["arrivals"], arrivals) << k;
    EXPECT_EQ(j["rows"][k]["served"], arrivals) << k;
  }
  // No row serves more per hour than the bound, which is the arrival rate here.
  const double bound = j["rows"][3]["served_per_h"];
  for (int k = 0; k < 3; ++k) EXPECT_LE(j["rows"][k]["served_per_h"].get<double>(), bound + 1e-9) << k;
  EXPECT_NE(testing::slurp(out / "compare.md").find("| SUMO native |"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "native" / "tripinfo.xml"));
  EXPECT_TRUE(std::filesystem::exists(out / "afada-single" / "metrics.json"));
}

// The default rule (inherit) on a comb lot (two-way dead-end aisles): neither afada
// row leaves a knot or a stuck vehicle (the priority rule locks this lot up within
// an hour: docs/reservation-protocol.md); a row of another rule says its rule.
TEST_F(ParkingCompare, TheInheritanceRuleOnACombLot) {
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/comb-48.map";
  const auto out = dir_ / "comb";
  const auto r = afada("parking compare " + lot + " --rate 150 --hours 0.5 --dwell exp:600 --drain 1800 " +
                       "--backend grid -q --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto j = nlohmann::json::parse(testing::slurp(out / "compare.json"));
  ASSERT_EQ(j["rows"].size(), 4U);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(j["rows"][k]["jams"], "0 deadlocks, 0 stuck") << k;
    EXPECT_GE(j["rows"][k]["served"].get<std::size_t>() * 10, j["rows"][k]["arrivals"].get<std::size_t>() * 9) << k;
  }
  const auto old = dir_ / "comb-priority";
  ASSERT_EQ(afada("parking compare " + lot + " --rate 150 --hours 0.5 --dwell exp:600 --drain 1800 " +
                  "--backend grid --rule priority -q --out " + old.string())
                .exit_code,
            0);
  const auto p = nlohmann::json::parse(testing::slurp(old / "compare.json"));
  EXPECT_EQ(p["rows"][0]["method"], "afada single-step (priority)");
  EXPECT_EQ(p["rows"][1]["method"], "afada multi-step (priority)");
  EXPECT_EQ(afada("parking compare " + lot + " --rate 60 --rule fastest --out " + (dir_ / "z").string()).exit_code,
            2);
}

TEST_F(ParkingCompare, BadInputExitsTwo) {
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
  EXPECT_EQ(afada("parking compare " + lot + " --rate 60 --backend moon --out " + (dir_ / "x").string()).exit_code, 2);
  EXPECT_EQ(afada("parking compare " + lot + " --out " + (dir_ / "y").string()).exit_code, 2);  // no --rate
  EXPECT_EQ(afada("parking compare --help").exit_code, 0);
}

// Every option is checked before any run, with its own name: a bad --drain used
// to run both afada rows (and write their metrics) before the native run refused
// it, or came back as a line of the afada rows' internal scenario text.
TEST_F(ParkingCompare, ABadDrainIsRefusedByNameBeforeAnyRun) {
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
  for (const char* drain : {"-1", "nan", "1e12", "inf"}) {
    const auto out = dir_ / (std::string("d") + drain);
    const auto r = afada("parking compare " + lot + " --rate 60 --hours 0.25 --dwell fixed:300 --backend grid -q " +
                         "--drain " + drain + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << drain << ": " << r.output();
    EXPECT_NE(r.err.find("--drain"), std::string::npos) << drain << ": " << r.err;
    EXPECT_EQ(r.err.find("afada parking compare:"), std::string::npos) << drain << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << drain << ": something was written";
  }
}

}  // namespace
}  // namespace afada
