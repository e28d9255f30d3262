// `afada parking capacity` through the binary, on the grid backend and a small lot
// so that each study takes about a second: its outputs, shards merged to the same
// bytes for any split, --jobs giving the same bytes, a resumed study equal to an
// uninterrupted one, a run reproduced by `parking compare`, and bad options and
// mismatched shards refused before anything is written.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_fixture.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;

const std::string kLot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
// 3 rates x 2 seeds x 2 methods = 12 runs of 12 minutes of demand each.
const std::string kStudy = kLot +
                           " --rates 60:300:120 --seeds 2 --methods afada,afada-multi --hours 0.2 --dwell exp:600 "
                           "--backend grid -q";

const std::vector<std::string> kOutputs = {"runs.csv",   "capacity.json", "capacity.md", "entered.svg",
                                           "served.svg", "queue.svg",     "search.svg"};

class Capacity : public testing::CliTest {
 protected:
  // A study's deterministic outputs, file by file.
  std::vector<std::string> outputs(const fs::path& dir) {
    std::vector<std::string> out;
    for (const std::string& f : kOutputs) out.push_back(testing::slurp(dir / f));
    return out;
  }
  void expect_same(const fs::path& a, const fs::path& b) {
    for (const std::string& f : kOutputs) {
      EXPECT_EQ(testing::slurp(a / f), testing::slurp(b / f)) << f << ": " << a << " against " << b;
    }
  }
  // The study run whole, once per test.
  fs::path whole() {
    const fs::path out = dir_ / "whole";
    if (!fs::exists(out)) {
      const auto r = afada("parking capacity " + kStudy + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 0) << r.output();
    }
    return out;
  }
};

TEST_F(Capacity, OneRowPerRunAndASummary) {
  const fs::path out = whole();
  for (const std::string& f : kOutputs) ASSERT_TRUE(fs::exists(out / f)) << f;
  EXPECT_TRUE(fs::exists(out / "wall_clock.json"));
  EXPECT_FALSE(fs::exists(dir_ / "whole.work"));  // removed once the outputs are complete
  const std::string csv = testing::slurp(out / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  EXPECT_EQ(csv.find("wall"), std::string::npos);
  const auto j = nlohmann::json::parse(testing::slurp(out / "capacity.json"));
  EXPECT_EQ(j["runs"], 12);
  EXPECT_EQ(j["parameters"]["rates_per_h"], (std::vector<double>{60, 180, 300}));
  EXPECT_EQ(j["parameters"]["rule"], "inherit");
  ASSERT_EQ(j["lots"].size(), 1U);
  ASSERT_EQ(j["lots"][0]["methods"].size(), 2U);
  for (const auto& m : j["lots"][0]["methods"]) {
    EXPECT_FALSE(m["decided"].get<std::string>().empty());
    ASSERT_EQ(m["rates"].size(), 3U);
    // Served per hour never above what arrived (the demand, within the Poisson spread).
    for (const auto& r : m["rates"]) {
      EXPECT_EQ(r["runs"], 2);
      EXPECT_LE(r["served_per_h"]["max"].get<double>(), 2.0 * r["rate_per_h"].get<double>());
      EXPECT_LE(r["served_per_h"]["min"].get<double>(), r["served_per_h"]["median"].get<double>());
    }
  }
  const std::string md = testing::slurp(out / "capacity.md");
  EXPECT_NE(md.find("| afada single-step (inherit) |"), std::string::npos) << md;
  EXPECT_NE(md.find("![served per hour](served.svg)"), std::string::npos);
  // Every row of the table by rate has the columns of its header.
  const auto bars = [](const std::string& line) { return std::count(line.begin(), line.end(), '|'); };
  const std::size_t header = md.find("| demand/h |");
  ASSERT_NE(header, std::string::npos);
  const long columns = bars(md.substr(header, md.find('\n', header) - header));
  for (std::size_t at = md.find("\n| 60 |"); at != std::string::npos; at = md.find("\n| ", at + 1)) {
    EXPECT_EQ(bars(md.substr(at + 1, md.find('\n', at + 1) - at - 1)), columns) << md.substr(at, 80);
  }
  const std::string svg = testing::slurp(out / "served.svg");
  EXPECT_NE(svg.find("demand (arrivals per hour)"), std::string::npos);
  EXPECT_NE(svg.find("<polygon"), std::string::npos);  // the seed spread
  EXPECT_NE(svg.find("afada multi-step"), std::string::npos);
}

TEST_F(Capacity, ShardsMergedGiveTheSameBytesForAnySplit) {
  const fs::path one = whole();
  for (const int n : {2, 3, 5}) {
    std::string dirs;
    for (int i = 1; i <= n; ++i) {
      const fs::path s = dir_ / fmt::format("s{}-{}", n, i);
      const auto r = afada("parking capacity " + kStudy + fmt::format(" --shard {}/{} --out ", i, n) + s.string());
      ASSERT_EQ(r.exit_code, 0) << r.output();
      dirs += ' ';
      dirs += s.string();
    }
    const fs::path merged = dir_ / fmt::format("merged{}", n);
    const auto r = afada("parking capacity-merge" + dirs + " -q --out " + merged.string());
    ASSERT_EQ(r.exit_code, 0) << r.output();
    expect_same(one, merged);
  }
}

TEST_F(Capacity, JobsGiveTheSameBytes) {
  const fs::path out = dir_ / "jobs";
  const auto r = afada("parking capacity " + kStudy + " --jobs 3 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  expect_same(whole(), out);
  const auto w = nlohmann::json::parse(testing::slurp(out / "wall_clock.json"));
  EXPECT_EQ(w["jobs"], 3);
  EXPECT_EQ(w["runs"].size(), 12U);
}

// Interrupted for real (SIGTERM once some runs are done), then the same command:
// it takes up the finished runs and gives what one run gives.
TEST_F(Capacity, AResumedStudyEqualsAnUninterruptedOne) {
  const fs::path out = dir_ / "resumed";
  const fs::path work = dir_ / "resumed.work";
  const std::string study = kLot +
                            " --rates 60:660:60 --seeds 2 --methods afada,afada-multi --hours 0.2 --dwell exp:600 "
                            "--backend grid -q";
  const std::string cmd = std::string(AFADA_BINARY) + " parking capacity " + study + " --out " + out.string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " 2>/dev/null").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for a few finished runs, then stop it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::size_t done = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    done = 0;
    if (fs::exists(work / "rows")) {
      for (const auto& e : fs::directory_iterator(work / "rows")) done += e.path().extension() == ".csv" ? 1 : 0;
    }
    if (done >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(done, 3U);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) GTEST_SKIP() << "the study finished before it was stopped";
  EXPECT_FALSE(fs::exists(out)) << "an interrupted study left its --out";
  ASSERT_TRUE(fs::exists(work / "plan.json"));
  const auto r = afada("parking capacity " + study.substr(0, study.size() - 3) + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_NE(r.err.find("resuming:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(work));
  const fs::path fresh = dir_ / "fresh";
  ASSERT_EQ(afada("parking capacity " + study + " --out " + fresh.string()).exit_code, 0);
  expect_same(fresh, out);
}

// A row reproduced alone: `parking compare` with the row's seed and rate finds the
// same services in the window as the study's afada run.
TEST_F(Capacity, ARowIsReproducedByCompare) {
  const fs::path out = whole();
  const std::string csv = testing::slurp(out / "runs.csv");
  // Run 10: 300/h, repetition 2 (seed 2), afada single-step.
  const std::size_t at = csv.find("\n10,");
  ASSERT_NE(at, std::string::npos);
  const auto cells = testing::cells_of(csv.substr(at + 1, csv.find('\n', at + 1) - at - 1));
  ASSERT_EQ(cells[2], "300");
  ASSERT_EQ(cells[4], "2");
  ASSERT_EQ(cells[5], "afada");
  const fs::path cmp = dir_ / "cmp";
  const auto r = afada("parking compare " + kLot + " --rate 300 --seed 2 --hours 0.2 --dwell exp:600 --drain 0 " +
                       "--backend grid -q --out " + cmp.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto j = nlohmann::json::parse(testing::slurp(cmp / "compare.json"));
  EXPECT_EQ(j["rows"][0]["arrivals"].get<std::size_t>(), std::stoul(cells[8]));
  EXPECT_DOUBLE_EQ(j["rows"][0]["served_per_h"].get<double>(), std::stod(cells[10]));
  EXPECT_NEAR(j["rows"][0]["entry_queue_mean"].get<double>(), std::stod(cells[12]), 1.0);
}

TEST_F(Capacity, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const fs::path out = dir_ / "bad";
  const std::string base = kLot + " --seeds 2 --backend grid --hours 0.1 --out " + out.string();
  for (const std::string& bad :
       {std::string(" --rates 300:100:50"), std::string(" --rates x"), std::string(" --rates 0:10:5"),
        std::string(" --rates 100 --seeds 0"), std::string(" --rates 100 --methods afada,bogus"),
        std::string(" --rates 100 --methods afada,afada"), std::string(" --rates 100 --hours 0"),
        std::string(" --rates 100 --shard 3/2"), std::string(" --rates 100 --rule fastest"),
        std::string(" --rates 100 --dwell exp:-1"), std::string(" --rates 100 --hours 0.01"),
        std::string(" --rates 100 --jobs 0"), std::string(" --rates 100 " + kLot)}) {
    const auto r = afada("parking capacity " + base + bad);
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_FALSE(r.err.empty()) << bad;
    EXPECT_FALSE(fs::exists(out)) << bad;
    EXPECT_FALSE(fs::exists(dir_ / "bad.work")) << bad;
  }
  // A lot that is no lot: its file and line.
  const std::string nolot = write("nolot.map", "type afada\nheight 1\nwidth 2\nmap\n..\n");
  const auto r = afada("parking capacity " + nolot + " --rates 100 --backend grid --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nolot.map"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A work folder of another study is refused, and left as it was.
  fs::create_directories(dir_ / "other.work");
  std::ofstream(dir_ / "other.work" / "plan.json") << "{\"parameters\": {}}\n";
  const auto o = afada("parking capacity " + kStudy + " --out " + (dir_ / "other").string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("another study"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "other"));
}

TEST_F(Capacity, MismatchedShardsAreRefused) {
  const auto shard = [&](const std::string& name, const std::string& extra) {
    const fs::path s = dir_ / name;
    const auto r = afada("parking capacity " + kStudy + extra + " --out " + s.string());
    EXPECT_EQ(r.exit_code, 0) << r.output();
    std::string arg = " ";  // (" " + s.string() trips GCC 12's -Wrestrict)
    arg += s.string();
    return arg;
  };
  const std::string a1 = shard("a1", " --shard 1/2");
  const std::string a2 = shard("a2", " --shard 2/2");
  const std::string b2 = shard("b2", " --shard 2/2 --seed 5");
  const std::string c3 = shard("c3", " --shard 3/3");
  const fs::path m = dir_ / "m";
  for (const std::string& dirs : {a1, a1 + b2, a1 + a1, a1 + c3, a1 + a2 + c3}) {
    const auto r = afada("parking capacity-merge" + dirs + " --out " + m.string());
    EXPECT_EQ(r.exit_code, 2) << dirs;
    EXPECT_FALSE(r.err.empty()) << dirs;
    EXPECT_FALSE(fs::exists(m)) << dirs;
  }
  // A shard whose rows were tampered with: a row missing.
  std::string csv = testing::slurp(dir_ / "a2" / "runs.csv");
  csv.erase(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n'));
  std::ofstream(dir_ / "a2" / "runs.csv") << csv;
  const auto r = afada("parking capacity-merge" + a1 + a2 + " --out " + m.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(m));
}

TEST_F(Capacity, Help) {
  const auto r = afada("parking capacity --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* o : {"--rates", "--seeds", "--methods", "--jobs", "--shard", "--work", "--rule", "--backend"}) {
    EXPECT_NE(r.out.find(o), std::string::npos) << o;
  }
  EXPECT_EQ(afada("parking capacity-merge --help").exit_code, 0);
}

}  // namespace
}  // namespace afada
