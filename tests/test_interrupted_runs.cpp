// Runs on SUMO are all or nothing whatever stops them: `afada run` (libsumo in
// process, or sumo through TraCI as a child), `parking native` and `experiment
// --backend sumo`, started as child processes and interrupted with SIGINT or
// SIGTERM before SUMO starts, while it runs, and at seeded random moments, or
// failing as SUMO starts. Afterwards --out holds the previous complete folder, a
// complete new one, or nothing; no scratch folder is left beside it or in the temp
// folder, and no SUMO process of the run is left (src/core/output_files.hpp,
// src/core/child_process.hpp).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_fixture.hpp"
#include "core/child_process.hpp"
#include "core/rng.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using Clock = std::chrono::steady_clock;
using Snapshot = std::map<std::string, std::string>;  // relative path -> bytes

// Every file under `dir`, with its bytes.
Snapshot snapshot(const fs::path& dir) {
  Snapshot s;
  if (!fs::exists(dir)) return s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) s[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return s;
}

// A complete `afada run` folder on SUMO: afada's files parse, and SUMO closed its own.
bool complete_sumo_run(const fs::path& dir) {
  for (const char* f : {"metrics.json", "moves.csv", "replay.sumocfg", "network.net.xml"}) {
    if (!fs::is_regular_file(dir / f)) return false;
  }
  if (!nlohmann::json::accept(slurp(dir / "metrics.json"))) return false;
  for (const auto& [f, end] : std::vector<std::pair<const char*, const char*>>{{"fcd.xml", "</fcd-export>"},
                                                                               {"tripinfo.xml", "</tripinfos>"},
                                                                               {"statistics.xml", "</statistics>"},
                                                                               {"summary.xml", "</summary>"}}) {
    if (slurp(dir / f).find(end) == std::string::npos) return false;
  }
  return true;
}

// The processes whose command line mentions `text` (a run's own folder): SUMO
// started through TraCI, say. Zombies have an empty command line.
std::vector<std::string> processes_mentioning(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.empty() || pid[0] < '1' || pid[0] > '9' || std::stoi(pid) == ::getpid()) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    for (char& c : cmd) c = c == '\0' ? ' ' : c;
    if (cmd.find(text) != std::string::npos) out.push_back(pid + ": " + cmd);
  }
  return out;
}

// Seeded random moments to interrupt a run at; fewer in the asan build, whose
// afada runs SUMO some five times slower.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kRandomMoments = 2;
#else
constexpr int kRandomMoments = 4;
#endif

class InterruptedRun : public testing::CliTest {
 protected:
  // A shipped scenario on libsumo, stretched by a finer SUMO step to a second or
  // two (so that interrupts land in the middle of it); through TraCI at SUMO's
  // usual step, which is slower already.
  std::vector<std::string> run_args(const std::string& client = "") const {
    std::vector<std::string> a{"afada", "run",   std::string(AFADA_SOURCE_DIR) + "/scenarios/lossy-multistep.yaml",
                               "-q",    "--out", (dir_ / "o").string()};
    if (client.empty()) {
      a.insert(a.end(), {"--sumo-step", "0.05"});
    } else {
      a.push_back(client);
    }
    return a;
  }

  ChildProcess start(const std::vector<std::string>& argv, std::vector<std::pair<std::string, std::string>> env = {}) {
    ChildSpec spec;
    spec.argv = argv;
    spec.program = AFADA_BINARY;
    spec.cwd = dir_;
    spec.env = std::move(env);
    spec.out = ChildOutput::Discard;
    spec.err = ChildOutput::Discard;
    return ChildProcess(spec);
  }

  // A scratch folder beside --out, once one exists.
  std::optional<fs::path> scratch() const {
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename().string().rfind(".o.", 0) == 0) return e.path();
    }
    return std::nullopt;
  }

  // Sends `sig` as a terminal (SIGINT: to the process group) or `kill` (SIGTERM:
  // to afada alone) would, and checks what is left.
  // With `may_finish`, the run may have ended before the signal came.
  void interrupt_and_check(ChildProcess& p, int sig, const Snapshot& before, const std::string& when,
                           bool may_finish = true) {
    ::kill(sig == SIGINT ? -p.pid() : p.pid(), sig);
    const int status = p.wait();
    EXPECT_TRUE(status == 128 + sig || (may_finish && status == 0)) << when << ": exit " << status;
    check_left(before, when + fmt::format(" (signal {}, exit {})", sig, status));
  }

  void check_left(const Snapshot& before, const std::string& when) {
    const fs::path out = dir_ / "o";
    if (fs::exists(out)) {
      const Snapshot now = snapshot(out);
      EXPECT_TRUE(now == before || complete_sumo_run(out))
          << when << ": --out holds neither the previous folder nor a complete one (" << now.size() << " files)";
    } else {
      EXPECT_TRUE(before.empty()) << when << ": the previous folder is gone";
    }
    EXPECT_FALSE(scratch()) << when << ": " << scratch()->string() << " was left";
    const auto left = processes_mentioning(dir_.string());
    EXPECT_TRUE(left.empty()) << when << ": " << (left.empty() ? "" : left.front());
  }
};

// Ctrl-C and kill at once, while the scenario is read and the network is built,
// before SUMO starts: no folder, or the previous one.
TEST_F(InterruptedRun, BeforeSumoStartsNothingOrThePreviousFolderIsLeft) {
  for (const int sig : {SIGINT, SIGTERM}) {
    for (const int ms : {0, 10, 50}) {
      fs::remove_all(dir_ / "o");
      ChildProcess p = start(run_args());
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      interrupt_and_check(p, sig, {}, fmt::format("no previous folder, after {} ms", ms));
    }
  }
  ChildProcess first = start(run_args());
  ASSERT_EQ(first.wait(), 0);
  const Snapshot before = snapshot(dir_ / "o");
  ASSERT_TRUE(complete_sumo_run(dir_ / "o"));
  for (const int sig : {SIGINT, SIGTERM}) {
    ChildProcess p = start(run_args());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    interrupt_and_check(p, sig, before, "a previous folder, after 20 ms");
    EXPECT_EQ(snapshot(dir_ / "o"), before);
  }
}

// Interrupted while SUMO writes its outputs (libsumo in afada's process, then sumo
// as a child through TraCI): SUMO's partial files go with the scratch folder.
TEST_F(InterruptedRun, DuringTheRunSumosPartialFilesGoWithTheScratchFolder) {
  ChildProcess first = start(run_args());
  ASSERT_EQ(first.wait(), 0);
  const Snapshot before = snapshot(dir_ / "o");
  for (const std::string& client : {std::string(), std::string("--traci")}) {
    for (const int sig : {SIGINT, SIGTERM}) {
      ChildProcess p = start(run_args(client));
      // Until SUMO has written some of its FCD output.
      const auto deadline = Clock::now() + std::chrono::seconds(60);
      bool writing = false;
      while (!writing && Clock::now() < deadline && !p.try_wait()) {
        std::error_code ec;
        const auto s = scratch();
        writing = s && fs::file_size(*s / "fcd.xml", ec) > 10000 && !ec;
        if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      ASSERT_TRUE(writing) << client << ": SUMO never wrote into the scratch folder";
      interrupt_and_check(p, sig, before, "SUMO running " + (client.empty() ? "in process" : client), false);
      EXPECT_EQ(snapshot(dir_ / "o"), before);
    }
  }
}

// At seeded random moments over the whole run, from the start to the commit.
TEST_F(InterruptedRun, AtRandomMomentsThePreviousOrACompleteFolderIsLeft) {
  const auto t0 = Clock::now();
  ChildProcess first = start(run_args());
  ASSERT_EQ(first.wait(), 0);
  const double full_s = std::chrono::duration<double>(Clock::now() - t0).count();
  Snapshot before = snapshot(dir_ / "o");
  Rng rng(21, StreamPurpose::Test);
  for (int k = 0; k < kRandomMoments; ++k) {
    const int sig = k % 2 == 0 ? SIGINT : SIGTERM;
    const double delay_s = rng.uniform(0.0, 1.1 * full_s);
    ChildProcess p = start(run_args());
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    interrupt_and_check(p, sig, before, fmt::format("case {}, after {:.3f} s of about {:.3f} s", k, delay_s, full_s));
    before = snapshot(dir_ / "o");  // a run that finished is the next one's previous folder
  }
}

// SUMO that fails as it starts (here a `sumo` that exits at once, found first in
// PATH, for TraCI and for `parking native`): exit non-zero, --out as it was.
TEST_F(InterruptedRun, ASumoStartErrorLeavesThePreviousFolder) {
  ChildProcess first = start(run_args());
  ASSERT_EQ(first.wait(), 0);
  const Snapshot before = snapshot(dir_ / "o");
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  {
    std::ofstream script(bin / "sumo");
    script << "#!/bin/sh\necho 'Error: no SUMO here' >&2\nexit 1\n";
  }
  fs::permissions(bin / "sumo", fs::perms::owner_all);
  const std::vector<std::pair<std::string, std::string>> env{
      {"PATH", bin.string() + ":" + std::string(std::getenv("PATH") != nullptr ? std::getenv("PATH") : "")}};
  ChildProcess traci = start(run_args("--traci"), env);
  EXPECT_NE(traci.wait(), 0);
  check_left(before, "sumo failing to start under TraCI");
  EXPECT_EQ(snapshot(dir_ / "o"), before);

  // parking native: SUMO's run fails; the previous lot folder stays.
  const std::string lot = std::string(AFADA_SOURCE_DIR) + "/parking/lot-50.map";
  const std::vector<std::string> native{
      "afada", "parking", "native", lot, "--rate", "60", "--hours", "0.05", "-q", "--out", (dir_ / "n").string()};
  ChildProcess ok = start(native);
  ASSERT_EQ(ok.wait(), 0);
  const Snapshot lot_before = snapshot(dir_ / "n");
  ASSERT_TRUE(lot_before.count("metrics.json"));
  ChildProcess failing = start(native, env);
  EXPECT_EQ(failing.wait(), 1);
  EXPECT_EQ(snapshot(dir_ / "n"), lot_before);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_NE(e.path().filename().string().rfind(".n.", 0), 0U) << e.path();
  }
}

// A killed `experiment --backend sumo` (one process, and worker processes with
// --jobs 2) leaves no scratch folder in the temp folder, nor beside --out.
TEST_F(InterruptedRun, AKilledSumoExperimentLeavesNoScratchFolder) {
  const fs::path tmp = dir_ / "tmp";
  fs::create_directories(tmp);
  for (const char* jobs : {"1", "2"}) {
    for (const int sig : {SIGINT, SIGTERM}) {
      ChildProcess p = start({"afada", "experiment", "paper", "--backend", "sumo", "--fields", "simple-loop", "--q",
                              "0.01", "--reps", "2", "--jobs", jobs, "-q", "--scenarios",
                              std::string(AFADA_SOURCE_DIR) + "/scenarios", "--out", (dir_ / "o").string()},
                             {{"TMPDIR", tmp.string()}});
      // Until a trial's SUMO network is there.
      const auto deadline = Clock::now() + std::chrono::seconds(60);
      bool started = false;
      while (!started && Clock::now() < deadline && !p.try_wait()) {
        for (const auto& e : fs::recursive_directory_iterator(tmp, fs::directory_options::skip_permission_denied)) {
          started = started || e.path().filename() == "network.net.xml";
        }
        if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      ASSERT_TRUE(started) << "no trial started";
      ::kill(sig == SIGINT ? -p.pid() : p.pid(), sig);
      const int status = p.wait();
      EXPECT_EQ(status, 128 + sig) << jobs << " jobs";
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // workers end after the parent's handler
      EXPECT_TRUE(fs::is_empty(tmp)) << jobs << " jobs, signal " << sig << ": "
                                     << fs::directory_iterator(tmp)->path().string();
      EXPECT_FALSE(fs::exists(dir_ / "o"));
      EXPECT_FALSE(scratch());
      const auto left = processes_mentioning(tmp.string());
      EXPECT_TRUE(left.empty()) << (left.empty() ? "" : left.front());
      fs::remove_all(tmp);
      fs::create_directories(tmp);
    }
  }
}

}  // namespace
}  // namespace afada
