// A capacity study spread over processes by existing engines, as docs/capacity.md
// shows: GNU parallel (scripts/capacity_parallel.sh) and a Slurm job array with a
// dependent merge job (scripts/capacity_slurm.sh) on a single-node Slurm that
// tests/slurm_single_node.sh starts and stops. Either way the merged study has the
// bytes of the same study run in one process. Skipped, saying why, only where the
// packages are missing (scripts/setup.sh installs them).
#include <gtest/gtest.h>
#include <signal.h>

#include "cli_fixture.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;

const std::string kSource = AFADA_SOURCE_DIR;
const std::string kStudy = kSource +
                           "/parking/lot-50.map --rates 60:300:120 --seeds 2 --methods afada,afada-multi --hours 0.2 "
                           "--dwell exp:600 --backend grid";
const std::vector<std::string> kOutputs = {"runs.csv",   "capacity.json", "capacity.md", "entered.svg",
                                           "served.svg", "queue.svg",     "search.svg"};

class CapacityCluster : public testing::CliTest {
 protected:
  fs::path one_process() {
    const fs::path out = dir_ / "one";
    const auto r = afada("parking capacity " + kStudy + " -q --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.output();
    return out;
  }
  void expect_same(const fs::path& a, const fs::path& b) {
    for (const std::string& f : kOutputs) {
      ASSERT_TRUE(fs::exists(b / f)) << b / f;
      EXPECT_EQ(testing::slurp(a / f), testing::slurp(b / f)) << f;
    }
  }
  static int exit_status(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128; }
};

TEST_F(CapacityCluster, GnuParallelShardsMergeToOneRun) {
  const auto [version_status, version] = testing::shell("parallel --version");
  if (exit_status(version_status) != 0 || version.find("GNU parallel") == std::string::npos) {
    GTEST_SKIP() << "GNU parallel is missing: install Debian's parallel (scripts/setup.sh)";
  }
  const fs::path out = dir_ / "par";
  const auto [status, output] =
      testing::shell("AFADA=" + std::string(AFADA_BINARY) + " bash " + kSource + "/scripts/capacity_parallel.sh 3 " +
                     out.string() + " --jobs 2 -- " + kStudy);
  ASSERT_EQ(exit_status(status), 0) << output;
  expect_same(one_process(), out);
  for (int i = 1; i <= 3; ++i) EXPECT_TRUE(fs::exists(out.string() + ".shards/" + std::to_string(i) + "/runs.csv"));
}

TEST_F(CapacityCluster, SlurmArrayShardsMergeToOneRun) {
  const fs::path out = dir_ / "slurm";
  const auto [status, output] =
      testing::shell("bash " + kSource + "/tests/slurm_single_node.sh " + (dir_ / "cluster").string() +
                     " -- env AFADA=" + std::string(AFADA_BINARY) + " bash " + kSource +
                     "/scripts/capacity_slurm.sh submit 3 " + out.string() + " --wait -- " + kStudy);
  if (exit_status(status) == 77) GTEST_SKIP() << output;
  ASSERT_EQ(exit_status(status), 0) << output;
  EXPECT_NE(output.find("merge: job"), std::string::npos) << output;
  expect_same(one_process(), out);
  EXPECT_TRUE(fs::exists(out.string() + ".shards/logs/merge.log"));
  // Every daemon stopped: none of ours still holds its pid file's process.
  for (const char* pid_file : {"slurmctld.pid", "slurmd.pid"}) {
    const std::string pid = testing::slurp(dir_ / "cluster" / pid_file);
    if (!pid.empty()) {
      EXPECT_NE(::kill(std::stoi(pid), 0), 0) << pid_file << " " << pid;
    }
  }
}

}  // namespace
}  // namespace afada
