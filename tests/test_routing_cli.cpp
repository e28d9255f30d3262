// `afada routing` as a user runs it: help, outputs, errors with file and line, and
// nothing written when a run cannot start.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::slurp;

class RoutingCli : public testing::CliTest {
 protected:
  const std::string map_ = std::string(AFADA_SOURCE_DIR) + "/networks/room-32-32-4.map";
};

TEST_F(RoutingCli, HelpListsTheOptions) {
  const CliResult r = afada("routing --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* opt : {"--seed", "--until", "--remove", "--add", "--crash", "--recover", "--loss", "--latency",
                          "--max-diameter", "--corrupt", "--dump-tables", "--json"}) {
    EXPECT_NE(r.output().find(opt), std::string::npos) << opt;
  }
  EXPECT_EQ(afada("--help").exit_code, 0);
}

TEST_F(RoutingCli, WritesTheReportAndTheTables) {
  const auto json = dir_ / "r.json";
  const auto csv = dir_ / "t.csv";
  const CliResult r = afada("routing " + map_ + " --seed 9 --crash 3,1@400 --loss 0.05 --json " + json.string() +
                            " --dump-tables " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_NE(r.output().find("converged after"), std::string::npos) << r.output();
  const auto j = nlohmann::json::parse(slurp(json));
  for (const char* key : {"cells", "links", "diameter", "seed", "parameters", "events", "messages", "wall_clock"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["cells"], 682);
  EXPECT_EQ(j["seed"], 9);
  EXPECT_EQ(j["parameters"]["loss"], 0.05);
  ASSERT_EQ(j["events"].size(), 2U);
  EXPECT_EQ(j["events"][1]["kind"], "crash");
  EXPECT_TRUE(j["events"][0]["converged_after_s"].is_number());
  EXPECT_GT(j["messages"]["routing_table"]["bytes"].get<double>(), 0.0);
  std::istringstream rows(slurp(csv));
  std::string header;
  std::getline(rows, header);
  EXPECT_EQ(header, "cell_x,cell_y,dest_x,dest_y,dist,next_x,next_y");
  std::size_t n = 0;
  for (std::string line; std::getline(rows, line);) ++n;
  EXPECT_GT(n, 681U * 600U);  // every live cell knows its whole (connected) room
}

TEST_F(RoutingCli, SameSeedGivesIdenticalJsonApartFromWallClock) {
  auto run = [&](const std::string& name) {
    const auto out = dir_ / name;
    EXPECT_EQ(afada("routing " + map_ + " -q --seed 5 --corrupt --latency-jitter 0.2 --json " + out.string()).exit_code,
              0);
    auto j = nlohmann::json::parse(slurp(out));
    j.erase("wall_clock");
    return j.dump();
  };
  EXPECT_EQ(run("a.json"), run("b.json"));
}

TEST_F(RoutingCli, EventsAtOneInstantApplyInCommandLineOrder) {
  // Replacing a cell: remove it, then plug a new one into the same place.
  const auto json = dir_ / "r.json";
  const CliResult r = afada("routing " + map_ + " -q --remove 3,1@200 --add 3,1@200 --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto j = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(j["events"].size(), 3U);
  EXPECT_EQ(j["events"][1]["kind"], "remove");
  EXPECT_EQ(j["events"][2]["kind"], "add");
  EXPECT_EQ(j["events"][2]["live_cells"], 682);
  // The other order is refused: there is a cell at (3,1) to add to.
  const CliResult refused = afada("routing " + map_ + " -q --add 3,1@200 --remove 3,1@200");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output().find("expected no cell at (3,1)"), std::string::npos) << refused.output();
}

TEST_F(RoutingCli, MalformedMapNamesFileAndLine) {
  const std::string bad = write("bad.map", "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n");
  const auto json = dir_ / "r.json";
  const CliResult r = afada("routing " + bad + " --json " + json.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output().find("bad.map:6:"), std::string::npos) << r.output();
  EXPECT_NE(r.output().find("expected one of"), std::string::npos) << r.output();
  EXPECT_FALSE(fs::exists(json));
}

TEST_F(RoutingCli, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const auto json = dir_ / "r.json";
  const std::string out = " --json " + json.string();
  struct Case {
    std::string args;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {"--crash 3,4", "expected X,Y@T"},
           {"--crash a,1@3", "expected X,Y@T"},
           {"--remove 0,0@10", "expected a cell at (0,0)"},  // blocked in room-32-32-4
           {"--recover 1,1@10", "expected a crashed cell"},
           {"--add 99,1@10", "outside the 32x32 map"},
           {"--crash 1,1@500 --until 100", "a scripted event happens later"},
           {"--loss 1.5", "--loss"},
           {"--max-diameter 0", "--max-diameter"},
           {"--recovery-state maybe", "--recovery-state"},
           {"--heartbeat-timeout 2", "must be longer than --heartbeat-period"},
           {"--until -3", "--until"},
           {"--until 1e13", "--until"},
           {"--until nan", "--until"},
           {"--loss nan", "--loss"},
           {"--latency nan", "--latency"},
           {"--seed -1", "--seed"},
           {"--seed 99999999999999999999", "--seed"},
           {"--crash 1,1@1e13", "times go up to"},
           {"--json /nonexistent/folder/r.json", "does not exist"},
           {"--json " + dir_.string(), "is a folder"},
           {"--dump-tables " + map_ + "/t.csv", "'" + map_ + "' is not a folder"},
           {"--json " + json.string() + " --dump-tables " + json.string(), "already the target of another output"},
       }) {
    const CliResult r = afada("routing " + map_ + " " + c.args + (c.args.find("--json") == 0 ? "" : out));
    EXPECT_EQ(r.exit_code, 2) << c.args << " -> " << r.output();
    EXPECT_NE(r.output().find(c.says), std::string::npos) << c.args << " -> " << r.output();
    EXPECT_FALSE(fs::exists(json)) << c.args;
  }
  for (const char* device : {"/dev/zero", "/dev/null"}) {
    const CliResult r = afada(std::string("routing ") + device + " -q");
    EXPECT_EQ(r.exit_code, 2) << device << " -> " << r.output();
    EXPECT_NE(r.err.find(std::string(device) + ": not a regular file"), std::string::npos) << r.err;
  }
  const CliResult missing = afada("routing " + (dir_ / "none.map").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output().find("none.map"), std::string::npos);
}

// What cannot run is refused before any work, with the estimate and the limit: the
// tables take 2 bytes per cell and map slot in every cell, so a 4096x4096 map (once
// accepted, and then never done: a BFS from each of its 16.8 million cells for the
// diameter alone) needs petabytes. --max-memory sets the limit (default: the
// machine's memory).
TEST_F(RoutingCli, WhatCannotRunIsRefusedWithTheEstimateAndTheLimit) {
  {
    std::ofstream big(dir_ / "big.map");
    big << "type octile\nheight 4096\nwidth 4096\nmap\n";
    const std::string row(4096, '.');
    for (int y = 0; y < 4096; ++y) big << row << '\n';
  }
  const auto [status, output] = testing::shell("timeout 120 " + std::string(AFADA_BINARY) + " routing " +
                                               (dir_ / "big.map").string() + " --until 1 -q");
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;  // not 124: refused at once
  EXPECT_NE(output.find("big.map: 16777216 cells"), std::string::npos) << output;
  EXPECT_NE(output.find("PB"), std::string::npos) << output;
  EXPECT_NE(output.find("more than the limit of"), std::string::npos) << output;
  EXPECT_NE(output.find("--max-memory"), std::string::npos) << output;

  // room-32-32-4: 682 cells on 1024 slots, about 6.3 MB.
  const auto json = dir_ / "r.json";
  const CliResult small = afada("routing " + map_ + " --until 1 -q --max-memory 1M --json " + json.string());
  EXPECT_EQ(small.exit_code, 2) << small.output();
  EXPECT_NE(small.err.find("about 6.3 MB"), std::string::npos) << small.err;
  EXPECT_NE(small.err.find("more than the limit of 1.0 MB (--max-memory)"), std::string::npos) << small.err;
  EXPECT_FALSE(fs::exists(json));
  const CliResult enough = afada("routing " + map_ + " --until 1 -q --max-memory 0.5G --json " + json.string());
  EXPECT_EQ(enough.exit_code, 0) << enough.output();
  for (const char* bad : {"0", "lots", "-1G", "1T5", "nan"}) {
    const CliResult r = afada("routing " + map_ + " --until 1 -q --max-memory " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output();
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << bad << ": " << r.err;
  }
}

}  // namespace
}  // namespace afada
