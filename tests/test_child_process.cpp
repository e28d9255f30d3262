// The one way afada runs other programs (core/child_process.hpp): an argument
// vector passed intact, its working folder and environment, exit code and output,
// the time limit and the interrupt stopping the child's whole process group, a
// missing program named; and every command that runs netconvert, sumo, sumo-gui or
// convert, with an --out no shell would survive, running nothing else.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_fixture.hpp"
#include "core/child_process.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using namespace std::chrono_literals;

// Whether process `pid` is still there (a zombie has ended).
bool alive(pid_t pid) {
  const std::string text = slurp(fmt::format("/proc/{}/stat", pid));
  const auto paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z' && text[paren + 2] != 'X';
}

// Waits (a minute at most) for every one of `pids` to have ended; the ones left.
std::vector<pid_t> survivors(const std::vector<pid_t>& pids) {
  std::vector<pid_t> left = pids;
  for (int i = 0; i < 6000 && !left.empty(); ++i) {
    std::erase_if(left, [](pid_t p) { return !alive(p); });
    if (!left.empty()) std::this_thread::sleep_for(10ms);
  }
  return left;
}

// Waits (a minute at most) for `file` to exist with something in it.
bool wait_for_file(const fs::path& file) {
  for (int i = 0; i < 6000; ++i) {
    std::error_code ec;
    if (fs::file_size(file, ec) > 0 && !ec) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

// The descendants of `pid`, read from /proc.
std::vector<pid_t> descendants(pid_t pid) {
  std::vector<std::pair<pid_t, pid_t>> parent_of;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string text = slurp(e.path() / "stat");
    const auto paren = text.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream rest(text.substr(paren + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    parent_of.emplace_back(std::stoi(name), ppid);
  }
  std::vector<pid_t> out{pid};
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (const auto& [child, parent] : parent_of) {
      if (parent == out[i]) out.push_back(child);
    }
  }
  out.erase(out.begin());
  return out;
}

ChildSpec spec_of(std::vector<std::string> argv) {
  ChildSpec s;
  s.argv = std::move(argv);
  s.out = ChildOutput::Capture;
  s.err = ChildOutput::Capture;
  return s;
}

// A path no shell command line survives: it ends a single-quoted word (the old
// `cd '{}' && ...`), and holds a double quote, spaces, $, backticks and a newline.
const std::string kHostile = "qq'; touch canary-1; echo ' \"dq\" $(touch canary-2) `touch canary-3` $HOME\nline two";

class ChildProcessTest : public testing::CliTest {};

// ---- the runner ------------------------------------------------------------------

TEST_F(ChildProcessTest, ArgumentsArePassedIntact) {
  const std::vector<std::string> args = {"a b", "it's", "\"dq\"", "$HOME", "`id`", "new\nline", "", "; touch canary"};
  std::vector<std::string> argv = {"printf", "[%s]\\n"};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildSpec s = spec_of(argv);
  s.cwd = dir_;
  const ChildResult r = run_child(s);
  EXPECT_EQ(r.status, 0) << r.err;
  std::string expected;
  for (const std::string& a : args) expected += "[" + a + "]\n";
  EXPECT_EQ(r.out, expected);
  EXPECT_FALSE(fs::exists(dir_ / "canary"));
}

TEST_F(ChildProcessTest, WorkingFolderAndEnvironmentAreTheChilds) {
  const fs::path cwd = dir_ / kHostile;
  fs::create_directories(cwd);
  ChildSpec s = spec_of({"sh", "-c", "pwd; printf '%s|%s' \"$AFADA_TEST_VALUE\" \"$HOME\""});
  s.cwd = cwd;
  s.env = {{"AFADA_TEST_VALUE", "x y'z $HOME"}, {"HOME", "/nowhere"}};  // a new one, and one over afada's
  const ChildResult r = run_child(s);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, fs::canonical(cwd).string() + "\nx y'z $HOME|/nowhere");
  EXPECT_NE(std::getenv("HOME"), nullptr);  // afada's own environment is left alone
  EXPECT_STRNE(std::getenv("HOME"), "/nowhere");
  EXPECT_EQ(std::getenv("AFADA_TEST_VALUE"), nullptr);
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().rfind("canary", 0), std::string::npos) << e.path();
  }
}

TEST_F(ChildProcessTest, ExitCodeAndOutputAreCaptured) {
  const ChildResult apart = run_child(spec_of({"sh", "-c", "echo out; echo err >&2; exit 3"}));
  EXPECT_EQ(apart.status, 3);
  EXPECT_FALSE(apart.timed_out);
  EXPECT_EQ(apart.out, "out\n");
  EXPECT_EQ(apart.err, "err\n");

  ChildSpec merged = spec_of({"sh", "-c", "echo one; echo two >&2; echo three"});
  merged.err = ChildOutput::ToStdout;
  const ChildResult m = run_child(merged);
  EXPECT_EQ(m.status, 0);
  EXPECT_EQ(m.out, "one\ntwo\nthree\n");
  EXPECT_EQ(m.err, "");

  // More than a pipe holds, on both streams at once.
  const ChildResult big =
      run_child(spec_of({"sh", "-c", "i=0; while [ $i -lt 20000 ]; do echo line $i; echo e $i >&2; i=$((i+1)); done"}));
  EXPECT_EQ(big.status, 0);
  EXPECT_EQ(std::count(big.out.begin(), big.out.end(), '\n'), 20000);
  EXPECT_EQ(std::count(big.err.begin(), big.err.end(), '\n'), 20000);

  const ChildResult killed = run_child(spec_of({"sh", "-c", "kill -9 $$"}));
  EXPECT_EQ(killed.status, 128 + SIGKILL);
}

TEST_F(ChildProcessTest, AFailureNamesTheProgramItsStatusAndTheEndOfItsStderr) {
  std::string script =
      "i=0; while [ $i -lt 50 ]; do echo noise $i >&2; i=$((i+1)); done; echo the last words >&2; "
      "exit 4";
  try {
    run_checked(spec_of({"sh", "-c", script}));
    FAIL() << "no error";
  } catch (const ChildError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("sh exited with status 4", 0), 0U) << what;
    EXPECT_NE(what.find("the last words"), std::string::npos) << what;
    EXPECT_EQ(what.find("noise 10\n"), std::string::npos) << "only the end: " << what;
  }
  EXPECT_EQ(last_lines("a\nb\nc\n", 2), "b\nc");
  EXPECT_EQ(last_lines("a\nb\nc", 5), "a\nb\nc");
  EXPECT_EQ(last_lines("", 5), "");
  EXPECT_EQ(last_lines("abcdef", 5, 3), "def");
}

TEST_F(ChildProcessTest, TheTimeLimitStopsTheWholeGroup) {
  // sh starts a sleep of its own and waits: both go at the limit.
  const ChildResult r = run_child(spec_of({"sh", "-c", "sleep 60 & echo $!; wait"}), 300ms);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.status, 128 + SIGTERM);
  const pid_t sleeper = std::stoi(r.out);
  EXPECT_TRUE(survivors({sleeper}).empty()) << "sleep " << sleeper << " outlived its group";
  try {
    run_checked(spec_of({"sh", "-c", "sleep 60"}), 200ms);
    FAIL() << "no error";
  } catch (const ChildError& e) {
    EXPECT_NE(std::string(e.what()).find("sh was stopped after its time limit of 0.2 s"), std::string::npos)
        << e.what();
  }
}

TEST_F(ChildProcessTest, AChildThatIgnoresSigtermIsKilled) {
  const fs::path pid_file = dir_ / "pid";
  ChildProcess c(spec_of({"sh", "-c", "trap '' TERM; sleep 60 & echo $! > \"$1\"; wait", "sh", pid_file.string()}));
  ASSERT_TRUE(wait_for_file(pid_file));
  const pid_t sleeper = std::stoi(slurp(pid_file));
  EXPECT_FALSE(c.try_wait().has_value());
  EXPECT_EQ(c.stop(100ms), 128 + SIGKILL);
  EXPECT_TRUE(survivors({sleeper}).empty());
}

TEST_F(ChildProcessTest, AMissingProgramIsNamed) {
  for (const auto& [program, message] : std::vector<std::pair<std::string, std::string>>{
           {"afada-no-such-program", "cannot run afada-no-such-program: not found in PATH (try apt)"},
           {"/nonexistent/afada-no-such-program", "cannot run /nonexistent/afada-no-such-program: no such file"},
       }) {
    ChildSpec s = spec_of({program, "x"});
    s.missing_hint = "try apt";
    try {
      run_child(s);
      FAIL() << program;
    } catch (const ChildError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0U) << e.what();
    }
  }
  ChildSpec elsewhere = spec_of({"true"});
  elsewhere.cwd = dir_ / "missing";
  EXPECT_THROW(
      {
        try {
          run_child(elsewhere);
        } catch (const ChildError& e) {
          EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
          throw;
        }
      },
      ChildError);
  EXPECT_TRUE(find_program("sh").has_value());
  EXPECT_FALSE(find_program("afada-no-such-program").has_value());
}

TEST_F(ChildProcessTest, ScratchFoldersAreUniqueAndRemovedWithAllTheyHold) {
  fs::path a_path, b_path;
  {
    const ScratchDir a(dir_, "scratch-");
    const ScratchDir b(dir_, "scratch-");
    a_path = a.path();
    b_path = b.path();
    EXPECT_NE(a_path, b_path);
    EXPECT_EQ(a_path.parent_path(), fs::absolute(dir_));
    EXPECT_EQ(a_path.filename().string().rfind("scratch-", 0), 0U);
    EXPECT_EQ(a_path.filename().string().size(), std::string("scratch-XXXXXX").size());
    EXPECT_EQ(fs::status(a_path).permissions() & fs::perms::all, fs::perms::owner_all);  // mkdtemp's 0700
    fs::create_directories(a_path / "sub" / "deeper");
    std::ofstream(a_path / "sub" / "deeper" / "f") << "x";
  }
  EXPECT_FALSE(fs::exists(a_path));
  EXPECT_FALSE(fs::exists(b_path));
  try {
    const ScratchDir c(dir_, "thrown-");
    a_path = c.path();
    throw std::runtime_error("out");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(a_path));
  EXPECT_THROW(ScratchDir(dir_ / "missing", "x-"), std::runtime_error);
}

// SIGINT while a child runs: its group is stopped, the scratch folders are removed,
// and the process ends by SIGINT as it would have without the handler.
TEST_F(ChildProcessTest, AnInterruptStopsTheChildrenAndRemovesTheScratchFolders) {
  const fs::path pid_file = dir_ / "pid", scratch_file = dir_ / "scratch";
  EXPECT_EXIT(
      {
        const ScratchDir s(dir_, "scratch-");
        fs::create_directories(s.path() / "sub");
        std::ofstream(s.path() / "sub" / "f") << "x";
        std::ofstream(scratch_file) << s.path().string();
        ChildProcess c(spec_of({"sh", "-c", "sleep 60 & echo $! > \"$1\"; wait", "sh", pid_file.string()}));
        if (!wait_for_file(pid_file)) std::_Exit(3);
        ::raise(SIGINT);
        std::_Exit(4);
      },
      ::testing::KilledBySignal(SIGINT), "");
  ASSERT_TRUE(fs::exists(pid_file));
  EXPECT_TRUE(survivors({std::stoi(slurp(pid_file))}).empty());
  ASSERT_TRUE(fs::exists(scratch_file));
  EXPECT_FALSE(fs::exists(slurp(scratch_file)));
}

// ---- the commands ----------------------------------------------------------------

class SpawnCli : public testing::CliTest {
 protected:
  // `afada ARGS`, each one an argument as given (no shell), run in dir_.
  testing::CliResult run(const std::vector<std::string>& args,
                         const std::vector<std::pair<std::string, std::string>>& env = {}) {
    ChildSpec s = spec_of({AFADA_BINARY});
    s.argv.insert(s.argv.end(), args.begin(), args.end());
    s.cwd = dir_;
    s.env = env;
    const ChildResult r = run_child(s);
    return {r.status, r.out, r.err};
  }

  // What a shell would have made of the hostile path: no file of that name anywhere.
  void expect_no_canary() {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().rfind("canary", 0), std::string::npos) << e.path();
    }
  }

  fs::path hostile() const { return dir_ / kHostile; }

  std::string tiny_scenario() {
    return write("tiny.yaml", "map: " AFADA_SOURCE_DIR
                              "/networks/open-8x8.map\nduration_s: 120\n"
                              "vehicles:\n  - {start: [0, 0], destinations: [[2, 1]]}\n");
  }

  // A folder for PATH holding `programs` as shell scripts with the given bodies.
  std::string fake_bin(const std::vector<std::pair<std::string, std::string>>& programs) {
    const fs::path bin = dir_ / "bin";
    fs::create_directories(bin);
    for (const auto& [name, body] : programs) {
      std::ofstream(bin / name) << "#!/bin/sh\n" << body;
      fs::permissions(bin / name, fs::perms::owner_all);
    }
    return bin.string();
  }

  // A stand-in for netconvert that starts a sleep and waits for it, after noting
  // both pids in AFADA_FAKE_DIR; with `workers_only`, only in afada's worker
  // processes (--worker-trials), the real one elsewhere.
  std::string hanging_netconvert(bool workers_only) {
    fs::create_directories(dir_ / "pids");
    const std::string hang =
        "sleep 60 &\necho \"$$ $!\" > \"$AFADA_FAKE_DIR/.tmp.$$\"\n"
        "mv \"$AFADA_FAKE_DIR/.tmp.$$\" \"$AFADA_FAKE_DIR/pids.$$\"\nwait\n";
    if (!workers_only) return fake_bin({{"netconvert", hang}});
    const auto real = find_program("netconvert");
    EXPECT_TRUE(real.has_value());
    const std::string pass_on = "if ! tr '\\0' ' ' < /proc/$PPID/cmdline | grep -q -- --worker-trials; then\n  exec " +
                                real.value_or("netconvert").string() + " \"$@\"\nfi\n";
    return fake_bin({{"netconvert", pass_on + hang}});
  }

  // afada started with ARGS and the hanging netconvert first in PATH (in its
  // workers only if `children` > 1); SIGINT once `children` netconverts run.
  // Returns afada's status and every process that was below it then.
  std::pair<int, std::vector<pid_t>> interrupt(const std::vector<std::string>& args, std::size_t children,
                                               std::vector<std::pair<std::string, std::string>> env = {}) {
    const std::string bin = hanging_netconvert(children > 1);
    ChildSpec s;
    s.argv = {AFADA_BINARY};
    s.argv.insert(s.argv.end(), args.begin(), args.end());
    s.cwd = dir_;
    env.emplace_back("PATH", bin + ":" + std::getenv("PATH"));
    env.emplace_back("AFADA_FAKE_DIR", (dir_ / "pids").string());
    s.env = env;
    ChildProcess afada(s);
    std::vector<pid_t> below;
    for (int i = 0; i < 6000; ++i) {
      std::size_t started = 0;
      for (const auto& e : fs::directory_iterator(dir_ / "pids")) {
        if (e.path().filename().string().rfind("pids.", 0) == 0) ++started;
      }
      if (started == children || afada.try_wait()) break;
      std::this_thread::sleep_for(10ms);
    }
    if (afada.try_wait()) return {-1, {}};
    // The script's `mv` may not have been reaped yet on a loaded machine: read the
    // tree once only the shells and their sleeps are left in it.
    const auto is_mv = [](pid_t p) { return slurp(fs::path("/proc") / std::to_string(p) / "comm") == "mv\n"; };
    for (int i = 0; i < 300; ++i) {
      below = descendants(afada.pid());
      if (std::none_of(below.begin(), below.end(), is_mv)) break;
      std::this_thread::sleep_for(10ms);
    }
    ::kill(afada.pid(), SIGINT);
    return {afada.wait(), below};
  }
};

TEST_F(SpawnCli, NetWithAHostileOut) {
  const testing::CliResult r =
      run({"net", AFADA_SOURCE_DIR "/networks/open-8x8.map", "-q", "--out", hostile().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"open-8x8.nod.xml", "open-8x8.edg.xml", "open-8x8.net.xml"}) {
    EXPECT_TRUE(fs::exists(hostile() / f)) << f;
  }
  // The same net as from a plain folder.
  ASSERT_EQ(run({"net", AFADA_SOURCE_DIR "/networks/open-8x8.map", "-q", "--out", "plain"}).exit_code, 0);
  EXPECT_EQ(slurp(hostile() / "open-8x8.net.xml"), slurp(dir_ / "plain" / "open-8x8.net.xml"));
  EXPECT_EQ(std::distance(fs::directory_iterator(hostile()), fs::directory_iterator()), 3) << "no scratch folder left";
  expect_no_canary();
}

TEST_F(SpawnCli, ParkingGenerateWithAHostileSumoFolder) {
  const testing::CliResult r = run({"parking", "generate", "--aisles", "2", "--bays-per-side", "2", "-q", "--sumo",
                                    hostile().string(), "--out", "lot.map"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "lot.map"));
  EXPECT_TRUE(fs::exists(hostile() / "lot.net.xml"));
  expect_no_canary();
}

TEST_F(SpawnCli, ParkingNativeAndCompareWithAHostileOut) {
  const std::vector<std::string> demand = {
      AFADA_SOURCE_DIR "/parking/demo-4x4.map", "--rate", "60", "--hours", "0.05", "--seed", "3", "-q"};
  std::vector<std::string> native = {"parking", "native"};
  native.insert(native.end(), demand.begin(), demand.end());
  native.insert(native.end(), {"--out", (hostile() / "native").string()});
  const testing::CliResult r = run(native);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(slurp(hostile() / "native" / "metrics.json"));
  EXPECT_EQ(m["sumo"]["exit_status"], 0);
  EXPECT_EQ(m["sumo"]["problem"], "");
  EXPECT_TRUE(fs::exists(hostile() / "native" / "sumo.log"));

  std::vector<std::string> compare = {"parking", "compare"};
  compare.insert(compare.end(), demand.begin(), demand.end());
  compare.insert(compare.end(), {"--backend", "grid", "--out", (hostile() / "compare").string()});
  const testing::CliResult c = run(compare);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(fs::exists(hostile() / "compare" / "compare.json"));
  expect_no_canary();
}

TEST_F(SpawnCli, SumoRunWithAHostileOut) {
  const std::string scenario = tiny_scenario();
  for (const char* client : {"", "--traci"}) {
    std::vector<std::string> args = {
        "run", scenario, "-q", "--backend", "sumo", "--out", (hostile() / (std::string("run") + client)).string()};
    if (*client != '\0') args.emplace_back(client);
    const testing::CliResult r = run(args);
    ASSERT_EQ(r.exit_code, 0) << client << r.err;
    const auto m = nlohmann::json::parse(slurp(hostile() / (std::string("run") + client) / "metrics.json"));
    EXPECT_EQ(m["done"], 1);
    EXPECT_TRUE(fs::exists(hostile() / (std::string("run") + client) / "network.net.xml"));
  }
  expect_no_canary();
}

TEST_F(SpawnCli, ScreenshotsWithAHostileOut) {
  if (!find_program("xvfb-run") || !find_program("convert") || !find_program("sumo-gui")) {
    GTEST_SKIP() << "needs xvfb-run, sumo-gui and convert";
  }
  const testing::CliResult r = run({"run", tiny_scenario(), "-q", "--screenshots", "20", "--out", hostile().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(hostile() / "frames" / "frame_00000.png"));
  EXPECT_EQ(slurp(hostile() / "run.gif").substr(0, 6), "GIF89a");
  expect_no_canary();
}

TEST_F(SpawnCli, AMissingNetconvertIsNamed) {
  fs::create_directories(dir_ / "empty");
  const testing::CliResult r = run({"net", AFADA_SOURCE_DIR "/networks/open-8x8.map", "-q", "--out", "net"},
                                   {{"PATH", (dir_ / "empty").string()}});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot run netconvert: not found in PATH (Debian package sumo: apt-get install -y sumo)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "net")) << "neither files nor a scratch folder";
}

TEST_F(SpawnCli, AMissingConvertIsNamed) {
  if (!find_program("xvfb-run") || !find_program("sumo-gui")) GTEST_SKIP() << "needs xvfb-run and sumo-gui";
  // All of /usr/bin but convert.
  const fs::path bin = dir_ / "usr-bin";
  fs::create_directories(bin);
  for (const auto& e : fs::directory_iterator("/usr/bin")) {
    if (e.path().filename() != "convert") fs::create_symlink(e.path(), bin / e.path().filename());
  }
  const testing::CliResult r =
      run({"run", tiny_scenario(), "-q", "--screenshots", "20", "--out", "shots"}, {{"PATH", bin.string()}});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pictures need convert (Debian package imagemagick)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "shots" / "run.gif"));
}

TEST_F(SpawnCli, AnInterruptedNetLeavesNoProcessAndNoScratchFolder) {
  const auto [status, below] =
      interrupt({"net", AFADA_SOURCE_DIR "/networks/open-8x8.map", "-q", "--out", hostile().string()}, 1);
  EXPECT_EQ(status, 128 + SIGINT);
  EXPECT_EQ(below.size(), 2U) << "the fake netconvert and its sleep";
  EXPECT_TRUE(survivors(below).empty());
  EXPECT_TRUE(fs::is_empty(hostile())) << "no scratch folder left";
  expect_no_canary();
}

TEST_F(SpawnCli, AnInterruptedExperimentStopsItsWorkersAndTheirChildren) {
  fs::create_directories(dir_ / "tmp");
  const auto [status, below] =
      interrupt({"experiment", "paper", "--backend", "sumo", "--fields", "simple-loop", "--q", "0.01", "--reps", "1",
                 "--jobs", "2", "-q", "--scenarios", AFADA_SOURCE_DIR "/scenarios", "--out", "exp"},
                2, {{"TMPDIR", (dir_ / "tmp").string()}});
  EXPECT_EQ(status, 128 + SIGINT);
  EXPECT_EQ(below.size(), 6U) << "two workers, each with a fake netconvert and its sleep";
  EXPECT_TRUE(survivors(below).empty());
  EXPECT_TRUE(fs::is_empty(dir_ / "tmp")) << "no afada-experiment-* folder left";
}

}  // namespace
}  // namespace afada
