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
    ::testing::Values(Golden{"corridor-swap", "grid", "d75dca6784b71717"}, Golden{"dynamic-round-trips", "grid", "ee9164738d0c8fff"},
                      Golden{"head-on-deadlock", "grid", "a3e3ed91fcc6c74c"}, Golden{"lossy-multistep", "grid", "b285914a285ea6b3"},
                      Golden{"mapf-random-32-32-10", "grid", "c02e9901a95bb120"}, Golden{"mapf-room-32-32-4", "grid", "769c6c7efe2c3f6b"},
                      Golden{"paper-simple-loop", "grid", "e7be98ec0d3d3f8a"}, Golden{"paper-two-bridge", "grid", "60869c680051f807"},
                      Golden{"paper-two-loop", "grid", "476facec591305fb"}, Golden{"parking-comb-48", "grid", "4622c0978ee1f500"},
                      Golden{"parking-comb-216", "grid", "0357a507115bad71"}, Golden{"parking-demo-4x4", "grid", "739561b6301a69ab"},
                      Golden{"parking-lot-200", "grid", "df53097c0f6d814e"}, Golden{"parking-mixed-200", "grid", "4d65cd9c7d225613"},
                      Golden{"parking-single-30", "grid", "b5f79b81f1b6262c"}, Golden{"parking-two-way-200", "grid", "cd59a20be6323236"},
                      Golden{"reconfigurable", "grid", "58b1b629b1fbdf52"}, Golden{"corridor-swap", "sumo", "b0b0e0d51f741ca0"},
                      Golden{"parking-demo-4x4", "sumo", "66323c6b5b1b05c0"}),
    [](const ::testing::TestParamInfo<Golden>& i) {
      std::string n = std::string(i.param.scenario) + "_" + i.param.backend;
      for (char& c : n) {
        if (c == '-') c = '_';
      }
      return n;
    });

}  // namespace
}  // namespace afada
