// `afada run` as a user runs it: both outputs and their shape, one seed one run,
// --seed, help, and bad scenarios refused by file and line with nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::slurp;

class RunCli : public testing::CliTest {
 protected:
  // Two vehicles swap corners of an open 4x4 grid, with message loss and move
  // jitter so that the seed matters.
  std::string busy_scenario() {
    return write("busy.yaml",
                 "name: busy\n"
                 "map: " +
                     std::string(AFADA_TEST_DATA_DIR) +
                     "/open-4x4.map\n"
                     "seed: 3\n"
                     "duration_s: 300\n"
                     "channel: {loss: 0.05, jitter_s: 0.01}\n"
                     "world: {move_time_s: 1, jitter_s: 0.3}\n"
                     "vehicles:\n"
                     "  - {name: a, start: [0, 0], destinations: [[3, 3]]}\n"
                     "  - {name: b, start: [3, 3], destinations: [[0, 0]]}\n");
  }

  const std::string reconfigurable_ = std::string(AFADA_SOURCE_DIR) + "/scenarios/reconfigurable.yaml";
};

TEST_F(RunCli, HelpMentionsTheOptions) {
  const CliResult r = afada("run --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"SCENARIO", "--out", "--seed", "--backend", "--quiet"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
  }
}

TEST_F(RunCli, MissingOutOrScenarioIsAUsageError) {
  const CliResult no_out = afada("run " + reconfigurable_);
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
  const CliResult no_file = afada("run " + (dir_ / "none.yaml").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(no_file.exit_code, 2);
  EXPECT_NE(no_file.err.find("none.yaml"), std::string::npos) << no_file.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  EXPECT_EQ(afada("run --out " + (dir_ / "o").string()).exit_code, 2);
}

TEST_F(RunCli, WritesMetricsAndMoves) {
  const fs::path out = dir_ / "new" / "folder";  // created if missing
  const CliResult r = afada("run " + reconfigurable_ + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "metrics.json"));
  ASSERT_TRUE(fs::exists(out / "moves.csv"));
  EXPECT_NE(r.out.find("reconfigurable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("metrics.json"), std::string::npos) << r.out;

  std::istringstream rows(slurp(out / "moves.csv"));
  std::string header;
  std::getline(rows, header);
  EXPECT_EQ(header, "vehicle,t_depart_s,t_arrive_s,from_x,from_y,to_x,to_y");
  std::size_t n = 0;
  for (std::string line; std::getline(rows, line);) {
    EXPECT_EQ(line.rfind("robot,", 0), 0U) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 6) << line;
    ++n;
  }
  EXPECT_GE(n, 2U);  // the entry and at least one move

  const auto j = nlohmann::json::parse(slurp(out / "metrics.json"));
  for (const char* key : {"seed", "parameters", "collisions", "illegal_moves", "deadlocks", "stalled", "vehicles",
                          "all_done", "messages", "wall_clock"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["parameters"]["protocol"]["reservation"], "single");
  EXPECT_EQ(j["parameters"]["events"].size(), 3U);
  EXPECT_EQ(j["collisions"], 0);
  EXPECT_EQ(j["illegal_moves"], 0);
  for (const char* key : {"detected", "open_at_end", "total_s"}) EXPECT_TRUE(j["deadlocks"].contains(key)) << key;
  EXPECT_TRUE(j["stalled"].is_object());
  ASSERT_EQ(j["vehicles"].size(), 1U);
  const auto& v = j["vehicles"][0];
  EXPECT_EQ(v["name"], "robot");
  EXPECT_TRUE(v["steps"].is_number_integer());
  EXPECT_GT(v["steps"].get<int>(), 0);
  EXPECT_TRUE(v["done"].is_boolean());
  EXPECT_TRUE(v.contains("completion_s"));
  EXPECT_EQ(j["all_done"], v["done"]);
  // The robot makes the round trip of the paper's demo.
  EXPECT_EQ(j["all_done"], true);
  EXPECT_TRUE(v["completion_s"].is_number());
  for (const char* kind :
       {"heartbeat", "routing_table", "reserve_request", "reserve_reply", "release", "vehicle_ask", "instruction"}) {
    ASSERT_TRUE(j["messages"].contains(kind)) << kind;
    EXPECT_GT(j["messages"][kind]["sent"].get<double>(), 0.0) << kind;
  }
  EXPECT_TRUE(j["wall_clock"].contains("seconds"));
}

TEST_F(RunCli, OneSeedOneRun) {
  const std::string scenario = busy_scenario();
  auto run = [&](const std::string& name, const std::string& extra) {
    const fs::path out = dir_ / name;
    const CliResult r = afada("run " + scenario + " -q --out " + out.string() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;  // -q
    auto j = nlohmann::json::parse(slurp(out / "metrics.json"));
    j.erase("wall_clock");
    return std::make_pair(slurp(out / "moves.csv"), j);
  };
  const auto [moves_a, metrics_a] = run("a", "");
  const auto [moves_b, metrics_b] = run("b", "");
  EXPECT_GT(moves_a.size(), 100U);
  EXPECT_EQ(moves_a, moves_b);
  EXPECT_EQ(metrics_a.dump(), metrics_b.dump());
  EXPECT_EQ(metrics_a["seed"], 3);

  const auto [moves_7, metrics_7] = run("seven", " --seed 7");
  EXPECT_EQ(metrics_7["seed"], 7);
  EXPECT_NE(moves_7, moves_a);  // the jitter and the losses are drawn anew
  EXPECT_NE(metrics_7.dump(), metrics_a.dump());
}

TEST_F(RunCli, BadScenarioIsRefusedByLineAndWritesNothing) {
  struct Case {
    std::string text;
    std::string says;
  };
  const std::string map = "map: " + std::string(AFADA_TEST_DATA_DIR) + "/open-4x4.map\n";
  const std::string vehicles = "vehicles:\n  - {start: [0, 0], destinations: [[3, 3]]}\n";
  for (const Case& c : std::vector<Case>{
           {map + "channel:\n  los: 0.1\n" + vehicles, "bad.yaml:3: channel: unknown key 'los'"},
           {map + vehicles + "  - {start: [0, 0], destinations: [[2, 2]]}\n", "bad.yaml:4: vehicles v0 and v1"},
           {map + "seed: 2\nname: a: b\n" + vehicles, "bad.yaml:3: not valid YAML"},
           {map + "vehicles:\n  - {start: [0, 4], destinations: [[3, 3]]}\n", "bad.yaml:3: start: (0,4) is outside"},
       }) {
    const std::string file = write("bad.yaml", c.text);
    const fs::path out = dir_ / "out";
    const CliResult r = afada("run " + file + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.text;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.text << " -> " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out / "metrics.json")) << c.text;
    EXPECT_FALSE(fs::exists(out / "moves.csv")) << c.text;
  }
  // Nor when the folder already exists.
  const fs::path out = dir_ / "existing";
  fs::create_directories(out);
  const CliResult r = afada("run " + write("bad.yaml", map + "seed: abc\n" + vehicles) + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:2: seed: expected a whole number"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(out));
}

TEST_F(RunCli, OutMustBeAFolder) {
  const std::string file = write("file", "x");
  const CliResult r = afada("run " + reconfigurable_ + " --out " + file);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), "x");
}

}  // namespace
}  // namespace afada

namespace afada {
namespace {

// SUMO is the default backend; `--backend grid` (or `backend: grid`) picks the grid.
class RunBackend : public testing::CliTest {};

// SUMO stands a car at the end of an edge into its cell: a start that no move
// leads into is refused before any work on SUMO, by the vehicle's line, and runs
// on the grid (found by the fuzzer: it was a logic error thrown after the network
// was built).
TEST_F(RunBackend, AStartNoMoveLeadsIntoIsRefusedOnSumo) {
  write("island.map", "type afada\nheight 2\nwidth 3\nmap\n..@\n@@.\n");
  const std::string yaml =
      write("s.yaml",
            "map: island.map\nduration_s: 5\nvehicles:\n  - {start: [0, 0], destinations: [[1, 0]]}\n"
            "  - {start: [2, 1], destinations: [[2, 1]]}\n");
  const CliResult r = afada("run " + yaml + " -q --out " + (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, 2) << r.output();
  EXPECT_NE(r.err.find("s.yaml:5: vehicle v1: start (2,1): no move leads into this cell"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o"));
  const CliResult grid = afada("run " + yaml + " -q --backend grid --out " + (dir_ / "o").string());
  EXPECT_EQ(grid.exit_code, 0) << grid.output();
}

// --out is replaced whole: a grid run into a folder a SUMO run used keeps none of
// SUMO's files, and a folder of other files is refused before any work.
TEST_F(RunBackend, AnOutputFolderIsReplacedWholeNeverMixed) {
  const std::string scenario = std::string(AFADA_SOURCE_DIR) + "/scenarios/corridor-swap.yaml";
  const auto out = dir_ / "o";
  ASSERT_EQ(afada("run " + scenario + " -q --out " + out.string()).exit_code, 0);
  ASSERT_TRUE(std::filesystem::exists(out / "fcd.xml"));
  ASSERT_EQ(afada("run " + scenario + " -q --backend grid --out " + out.string()).exit_code, 0);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(out)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"metrics.json", "moves.csv"}));
  for (const auto& e : std::filesystem::directory_iterator(dir_)) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();  // no scratch folder left
  }
  const auto mine = dir_ / "mine";
  std::filesystem::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep";
  const CliResult r = afada("run " + scenario + " -q --backend grid --out " + mine.string());
  EXPECT_EQ(r.exit_code, 2) << r.output();
  EXPECT_NE(r.err.find("--out " + mine.string() + ": holds files that afada did not write"), std::string::npos)
      << r.err;
  EXPECT_EQ(testing::slurp(mine / "notes.txt"), "keep");
  EXPECT_FALSE(std::filesystem::exists(mine / "metrics.json"));
}

TEST_F(RunBackend, SumoByDefaultGridOnRequest) {
  const std::string scenario = std::string(AFADA_SOURCE_DIR) + "/scenarios/corridor-swap.yaml";
  const auto sumo_dir = dir_ / "sumo";
  ASSERT_EQ(afada("run " + scenario + " -q --out " + sumo_dir.string()).exit_code, 0);
  const auto m = nlohmann::json::parse(testing::slurp(sumo_dir / "metrics.json"));
  EXPECT_EQ(m["parameters"]["backend"], "sumo");
  EXPECT_EQ(m["backend"]["name"], "sumo");
  EXPECT_EQ(m["backend"]["collisions_our_oracle"], 0);
  for (const char* f : {"fcd.xml", "tripinfo.xml", "replay.sumocfg", "network.net.xml"}) {
    EXPECT_TRUE(std::filesystem::exists(sumo_dir / f)) << f;
  }
  const auto grid_dir = dir_ / "grid";
  ASSERT_EQ(afada("run " + scenario + " -q --backend grid --out " + grid_dir.string()).exit_code, 0);
  const auto g = nlohmann::json::parse(testing::slurp(grid_dir / "metrics.json"));
  EXPECT_EQ(g["parameters"]["backend"], "grid");
  EXPECT_FALSE(g.contains("backend"));
  EXPECT_FALSE(std::filesystem::exists(grid_dir / "fcd.xml"));
  // Pictures need SUMO.
  EXPECT_EQ(afada("run " + scenario + " -q --backend grid --screenshots 5 --out " + (dir_ / "x").string()).exit_code,
            2);
}

// The same run through libtraci: `sumo` as a child process (--traci), and a live
// sumo-gui (--gui, here on xvfb-run's display), paced at real time after the
// warm-up. The cells drive the same moves; without a display --gui says so.
TEST_F(RunBackend, TraciAndGuiDriveTheSameRunAsLibsumo) {
  const std::string scenario = write("tiny.yaml", "map: " AFADA_SOURCE_DIR
                                                  "/networks/open-8x8.map\nduration_s: 120\n"
                                                  "vehicles:\n  - {start: [0, 0], destinations: [[2, 1]]}\n");
  const auto run = [&](const std::string& name, const std::string& flags, const std::string& prefix = "") {
    const auto out = dir_ / name;
    const auto [status, output] = testing::shell(prefix + AFADA_BINARY + " run " + scenario + " -q " + flags +
                                                 " --out " + out.string() + " 2>&1");
    EXPECT_EQ(status, 0) << output;
    return out;
  };
  const auto in_process = run("libsumo", "");
  const auto traci = run("traci", "--traci");
  const auto gui = run("gui", "--gui", "xvfb-run -a ");
  const auto m = nlohmann::json::parse(testing::slurp(in_process / "metrics.json"));
  EXPECT_EQ(m["backend"]["client"], "libsumo");
  EXPECT_EQ(m["done"], 1);
  for (const auto& [dir, program] : {std::pair{traci, "sumo"}, std::pair{gui, "sumo-gui"}}) {
    const auto t = nlohmann::json::parse(testing::slurp(dir / "metrics.json"));
    EXPECT_EQ(t["backend"]["client"], "libtraci");
    EXPECT_EQ(t["backend"]["program"], program);
    EXPECT_EQ(testing::slurp(dir / "moves.csv"), testing::slurp(in_process / "moves.csv"));
    EXPECT_EQ(t["backend"]["collisions_our_oracle"], 0);
  }
  // Real time after the warm-up: the wall clock saw at least the scenario's time.
  const auto g = nlohmann::json::parse(testing::slurp(gui / "metrics.json"));
  EXPECT_GE(g["wall_clock"]["seconds"].get<double>(), g["end_s"].get<double>() - 0.5);

  const auto [status, output] = testing::shell("env -u DISPLAY " + std::string(AFADA_BINARY) + " run " + scenario +
                                               " -q --gui --out " + (dir_ / "x").string() + " 2>&1");
  EXPECT_EQ(status, 1 << 8) << output;
  EXPECT_NE(output.find("--gui needs a display"), std::string::npos) << output;
  EXPECT_EQ(afada("run " + scenario + " -q --backend grid --traci --out " + (dir_ / "y").string()).exit_code, 2);
}

// --fcd-every: SUMO's FCD and summary only every so many seconds (a big run's
// every step is gigabytes); the rest of the run is the same.
TEST_F(RunBackend, FcdEveryThinsTheFcdAndSummaryOnly) {
  const std::string scenario = std::string(AFADA_SOURCE_DIR) + "/scenarios/corridor-swap.yaml";
  ASSERT_EQ(afada("run " + scenario + " -q --out " + (dir_ / "all").string()).exit_code, 0);
  ASSERT_EQ(afada("run " + scenario + " -q --fcd-every 5 --out " + (dir_ / "some").string()).exit_code, 0);
  const auto count = [](const std::string& text, const std::string& tag) {
    std::size_t n = 0;
    for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) ++n;
    return n;
  };
  for (const auto& [file, tag] : {std::pair{"fcd.xml", "<timestep"}, std::pair{"summary.xml", "<step "}}) {
    const std::size_t all = count(testing::slurp(dir_ / "all" / file), tag);
    const std::size_t some = count(testing::slurp(dir_ / "some" / file), tag);
    EXPECT_GT(all, 40 * some) << file;  // every 0.1 s against every 5 s
    EXPECT_GT(some, 2U) << file;
  }
  EXPECT_EQ(testing::slurp(dir_ / "some" / "moves.csv"), testing::slurp(dir_ / "all" / "moves.csv"));
  EXPECT_EQ(afada("run " + scenario + " -q --fcd-every 0 --out " + (dir_ / "x").string()).exit_code, 2);
}

// Two threads (the default): the cells' events of each step run beside SUMO's
// step, and what they ask of SUMO is sent before the next. The run is the same as with
// --one-thread, byte for byte: moves, metrics but the wall clock, the replay, and
// what SUMO itself wrote (its file headers name the folder and the date). The same
// run, a lot under Poisson demand, is also checked for safety on both oracles.
TEST_F(RunBackend, TwoThreadsGiveTheSameRunAsOne) {
  const std::string scenario = write("lot.yaml", "map: " AFADA_SOURCE_DIR
                                                 "/parking/lot-50.map\nseed: 3\nduration_s: 900\n"
                                                 "parking: {rate_per_h: 900, duration_s: 600, dwell: exp:300}\n");
  ASSERT_EQ(afada("run " + scenario + " -q --out " + (dir_ / "two").string()).exit_code, 0);
  ASSERT_EQ(afada("run " + scenario + " -q --one-thread --out " + (dir_ / "one").string()).exit_code, 0);
  const auto metrics = [&](const char* run) {
    auto m = nlohmann::json::parse(testing::slurp(dir_ / run / "metrics.json"));
    const nlohmann::json wall = m["wall_clock"];
    m.erase("wall_clock");
    return std::pair{m, wall};
  };
  const auto [two, two_wall] = metrics("two");
  const auto [one, one_wall] = metrics("one");
  EXPECT_EQ(two_wall["threads"], 2);
  EXPECT_GT(two_wall["events_beside_sumo_step_s"].get<double>(), 0.0);  // events did run beside the step
  EXPECT_EQ(one_wall["threads"], 1);
  EXPECT_EQ(one_wall["events_beside_sumo_step_s"].get<double>(), 0.0);
  // Where the time outside SUMO's step went: parts that fit in it.
  for (const auto& wall : {one_wall, two_wall}) {
    const double outside = wall["seconds"].get<double>() - wall["in_sumo_step_s"].get<double>();
    double parts = 0.0;
    for (const char* part : {"events", "waiting_for_events", "sumo_commands", "oracle", "arrivals_and_pictures"}) {
      const double s = wall["outside_sumo_step_s"][part].get<double>();
      EXPECT_GE(s, 0.0) << part;
      parts += s;
    }
    EXPECT_GT(wall["outside_sumo_step_s"]["sumo_commands"].get<double>(), 0.0);
    EXPECT_GT(wall["outside_sumo_step_s"]["oracle"].get<double>(), 0.0);
    EXPECT_LE(parts, outside + 1e-6);
  }
  EXPECT_EQ(one_wall["outside_sumo_step_s"]["waiting_for_events"].get<double>(), 0.0);  // nothing beside to wait for
  EXPECT_GT(one_wall["outside_sumo_step_s"]["events"].get<double>(), 0.0);
  EXPECT_EQ(two, one);
  EXPECT_GT(two["parking"]["served"].get<int>(), 20);
  // A lot under Poisson demand on SUMO: no collision on either oracle, SUMO refused
  // nothing and lost nobody; and the parking counts agree with the moves.
  const nlohmann::json& backend = two["backend"];
  EXPECT_EQ(backend["collisions_our_oracle"], 0);
  EXPECT_EQ(backend["collisions_sumo"], 0);
  EXPECT_TRUE(backend["sumo_errors"].empty()) << backend["sumo_errors"];
  EXPECT_EQ(backend["vanished"], 0);
  std::set<std::string> entered, left;
  std::istringstream rows(testing::slurp(dir_ / "two" / "moves.csv"));
  std::string row;
  std::getline(rows, row);
  ASSERT_EQ(row, "vehicle,t_depart_s,t_arrive_s,from_x,from_y,to_x,to_y");
  while (std::getline(rows, row)) {
    const std::vector<std::string> field = testing::cells_of(row);
    ASSERT_EQ(field.size(), 7U) << row;
    if (field[3].empty()) entered.insert(field[0]);  // no cell to come from
    if (field[5].empty()) left.insert(field[0]);     // none to go to
  }
  const nlohmann::json& lot = two["parking"];
  EXPECT_EQ(lot["entered"].get<std::size_t>(), entered.size());
  EXPECT_EQ(lot["served"].get<std::size_t>() + lot["unserved"].get<std::size_t>(), left.size());
  EXPECT_EQ(lot["inside_at_end"].get<std::size_t>(), entered.size() - left.size());
  // After SUMO's header comment, and without the summary's wall-clock durations.
  const auto body = [&](const char* run, const char* file) {
    std::string text = testing::slurp(dir_ / run / file);
    if (const std::size_t end = text.find("-->"); end != std::string::npos) text.erase(0, end);
    for (std::size_t at = text.find(" duration=\""); at != std::string::npos; at = text.find(" duration=\"", at)) {
      text.erase(at, text.find('"', at + 11) + 1 - at);
    }
    return text;
  };
  for (const char* f : {"moves.csv", "occupancy.csv", "replay.rou.xml", "fcd.xml", "tripinfo.xml", "summary.xml"}) {
    const std::string a = body("two", f);
    EXPECT_GT(a.size(), 100U) << f;
    EXPECT_TRUE(a == body("one", f)) << f;
  }
}

// --sumo-step: SUMO's step length; recorded in the metrics; whole milliseconds only.
TEST_F(RunBackend, SumoStepSetsSumosStepLength) {
  const std::string scenario = std::string(AFADA_SOURCE_DIR) + "/scenarios/corridor-swap.yaml";
  ASSERT_EQ(afada("run " + scenario + " -q --sumo-step 0.5 --out " + (dir_ / "coarse").string()).exit_code, 0);
  const auto m = nlohmann::json::parse(testing::slurp(dir_ / "coarse" / "metrics.json"));
  EXPECT_DOUBLE_EQ(m["backend"]["step_s"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(m["parameters"]["sumo_step_s"].get<double>(), 0.5);
  EXPECT_NE(testing::slurp(dir_ / "coarse" / "replay.sumocfg").find("<step-length value=\"0.5\"/>"), std::string::npos);
  const auto bad = afada("run " + scenario + " -q --sumo-step 0.0125 --out " + (dir_ / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output().find("whole milliseconds"), std::string::npos) << bad.output();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad" / "metrics.json"));
}

// A scenario whose map the routing cannot hold in memory is refused by the line
// of its map, with the estimate and the limit, before anything runs or is written.
TEST_F(RunCli, AMapTooLargeToRouteIsRefusedBeforeTheRun) {
  const fs::path out = dir_ / "o";
  const std::string yaml =
      write("s.yaml", "name: tight\nmap: " + std::string(AFADA_SOURCE_DIR) +
                          "/networks/room-32-32-4.map\nvehicles:\n  - {start: [1, 1], destinations: [[3, 3]]}\n");
  const CliResult r = afada("run " + yaml + " --backend grid -q --max-memory 2M --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output();
  EXPECT_NE(r.err.find("s.yaml:2: map: 682 cells"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than the limit of 2.0 MB (--max-memory)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const CliResult ok = afada("run " + yaml + " --backend grid -q --max-memory 64M --out " + out.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output();
}

// One parser for seeds, in every command and in the YAML: the range is
// [0, 2^63 - 1], and anything else is refused by name rather than clamped or
// wrapped (99999999999999999999 used to become 2^63 - 1 for run and experiment,
// -1 became 2^64 - 1 for routing and parking demand).
TEST_F(RunCli, SeedsOutOfRangeAreRefusedAlikeEverywhere) {
  const std::string range = "expected a whole number in [0, 9223372036854775807]";
  const std::string map = std::string(AFADA_SOURCE_DIR) + "/networks/open-8x8.map";
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
  const fs::path out = dir_ / "o";
  const std::vector<std::string> commands{
      "run " + reconfigurable_ + " --backend grid -q --out " + out.string() + " --seed ",
      "routing " + map + " -q --json " + (out / "r.json").string() + " --seed ",
      "experiment paper --fields simple-loop --reps 1 --jobs 1 -q --out " + out.string() + " --seed ",
      "parking demand " + lot + " --rate 10 -q --out " + (out / "d.csv").string() + " --seed ",
  };
  for (const std::string& cmd : commands) {
    for (const char* seed : {"99999999999999999999", "9223372036854775808", "-1", "1.5", "x", "''"}) {
      const CliResult r = afada(cmd + seed);
      EXPECT_EQ(r.exit_code, 2) << cmd << seed << " -> " << r.output();
      EXPECT_NE(r.err.find("--seed"), std::string::npos) << cmd << seed << " -> " << r.err;
      EXPECT_NE(r.err.find(range), std::string::npos) << cmd << seed << " -> " << r.err;
      EXPECT_FALSE(fs::exists(out)) << cmd << seed;
    }
  }
  // The largest is taken, and written back as it was given.
  const CliResult top =
      afada("routing " + map + " -q --until 1 --seed 9223372036854775807 --json " + (dir_ / "top.json").string());
  ASSERT_EQ(top.exit_code, 0) << top.output();
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "top.json"))["seed"], 9223372036854775807ULL);
  // The YAML says the same.
  const std::string yaml = write("s.yaml", "map: " + map + "\nseed: 99999999999999999999\n" +
                                               "vehicles:\n  - {start: [0, 0], destinations: [[3, 3]]}\n");
  const CliResult file = afada("run " + yaml + " --backend grid -q --out " + out.string());
  EXPECT_EQ(file.exit_code, 2) << file.output();
  EXPECT_NE(file.err.find("s.yaml:2: seed: " + range), std::string::npos) << file.err;
}

}  // namespace
}  // namespace afada
