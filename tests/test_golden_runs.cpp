// Golden hashes of whole runs: every shipped scenario's moves and metrics (without
// the wall clock and the scenario's file name), on the grid and, for two of them,
// on SUMO with SUMO's own outputs below their header comment. A refactoring must
// leave them alone; a change of behaviour on purpose updates them, with the reason
// in the commit message (the failure prints the new value).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.hpp"
#include "core/hash.hpp"

namespace afada {
namespace {

struct Golden {
  const char* scenario;
  const char* backend;
  const char* hash;
};

// SUMO writes its options and the time into a header comment: the rest is compared.
std::string below_header(const std::string& xml) {
  const std::size_t end = xml.find("-->");
  return end == std::string::npos ? xml : xml.substr(end + 3);
}

void PrintTo(const Golden& g, std::ostream* os) { *os << g.scenario << " on " << g.backend; }

class GoldenRuns : public testing::CliTest, public ::testing::WithParamInterface<Golden> {};

TEST_P(GoldenRuns, SameBytesAsRecorded) {
  const Golden g = GetParam();
  const auto out = dir_ / "run";
  const auto r = afada(std::string("run ") + AFADA_SOURCE_DIR + "/scenarios/" + g.scenario + ".yaml --backend " +
                       g.backend + " -q --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  nlohmann::ordered_json m = nlohmann::ordered_json::parse(testing::slurp(out / "metrics.json"));
  m.erase("wall_clock");
  m.erase("scenario");  // names the file as given
  std::string text = m.dump(1) + testing::slurp(out / "moves.csv");
  if (std::string(g.backend) == "sumo") {
    for (const char* f : {"fcd.xml", "tripinfo.xml", "collisions.xml", "replay.rou.xml"}) {
      text += below_header(testing::slurp(out / f));
    }
  }
  EXPECT_EQ(fnv1a64_hex(text), g.hash) << g.scenario << " on " << g.backend;
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, GoldenRuns,
    ::testing::Values(Golden{"corridor-swap", "grid", "47b5f7ec2af1476a"}, Golden{"dynamic-round-trips", "grid", "afb32cf74c0fa1ea"},
                      Golden{"head-on-deadlock", "grid", "182b4153da92ab73"}, Golden{"lossy-multistep", "grid", "e7a24d05f5a35736"},
                      Golden{"mapf-random-32-32-10", "grid", "5b0896488e854bab"}, Golden{"mapf-room-32-32-4", "grid", "e34428d4a4a7ad24"},
                      Golden{"paper-simple-loop", "grid", "aec71852c8de8b57"}, Golden{"paper-two-bridge", "grid", "a2c1b4925a6ee3ee"},
                      Golden{"paper-two-loop", "grid", "93adfe4110ae25b2"}, Golden{"parking-comb-48", "grid", "395718b8b97257d5"},
                      Golden{"parking-comb-216", "grid", "5bf7d89625786738"}, Golden{"parking-demo-4x4", "grid", "11fdb7b0162bcfd8"},
                      Golden{"parking-lot-200", "grid", "c077badef3b1e23f"}, Golden{"parking-mixed-200", "grid", "aa6a74022a9e1de2"},
                      Golden{"parking-single-30", "grid", "0452b05d11c5607d"}, Golden{"parking-two-way-200", "grid", "238a3714e228eaad"},
                      Golden{"reconfigurable", "grid", "3de9800b9ad5d02d"}, Golden{"corridor-swap", "sumo", "c8495abeecadcf09"},
                      Golden{"parking-demo-4x4", "sumo", "d215cd79584d0e0d"}),
    [](const ::testing::TestParamInfo<Golden>& i) {
      std::string n = std::string(i.param.scenario) + "_" + i.param.backend;
      for (char& c : n) {
        if (c == '-') c = '_';
      }
      return n;
    });

}  // namespace
}  // namespace afada
