// OutputFolder: a command's output folder, all or nothing (core/output_files.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::slurp;

class OutputFolderTest : public testing::CliTest {
 protected:
  void put(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  // The names in `dir` that start with a dot: scratch folders left behind.
  std::vector<std::string> hidden(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name[0] == '.') out.push_back(name);
    }
    return out;
  }
};

TEST_F(OutputFolderTest, WritesIntoAScratchFolderBesideTheTargetAndPutsItInPlace) {
  const fs::path target = dir_ / "a" / "out";  // its parent is created too
  OutputFolder f(target, "--out");
  EXPECT_EQ(f.path().parent_path(), fs::weakly_canonical(dir_ / "a"));
  EXPECT_EQ(f.path().filename().string().rfind(".out.partial-", 0), 0U) << f.path();
  EXPECT_FALSE(fs::exists(target));  // nothing there before the commit
  put(f.path() / "metrics.json", "{}\n");
  put(f.path() / "sub" / "x.txt", "x");
  const fs::path scratch = f.path();
  f.commit();
  EXPECT_EQ(slurp(target / "metrics.json"), "{}\n");
  EXPECT_EQ(slurp(target / "sub" / "x.txt"), "x");
  EXPECT_FALSE(fs::exists(scratch));
  EXPECT_TRUE(hidden(dir_ / "a").empty());
  // What mkdir would have made, not mkdtemp's owner-only folder.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<unsigned>(fs::status(target).permissions()) & 0777U, 0777U & ~mask);
}

// A second run replaces the first one's folder whole: none of its files stay.
TEST_F(OutputFolderTest, AnAfadaOutputFolderIsReplacedWhole) {
  const fs::path target = dir_ / "out";
  put(target / "metrics.json", "old");
  put(target / "fcd.xml", "stale SUMO output");
  put(target / "frames" / "frame_00000.png", "old frame");
  {
    OutputFolder f(target, "--out");
    put(f.path() / "metrics.json", "new");
    f.commit();
  }
  EXPECT_EQ(slurp(target / "metrics.json"), "new");
  EXPECT_FALSE(fs::exists(target / "fcd.xml"));
  EXPECT_FALSE(fs::exists(target / "frames"));
  EXPECT_TRUE(hidden(dir_).empty());
  // An empty folder, and "out/", are taken as well.
  fs::create_directories(dir_ / "empty");
  OutputFolder e((dir_ / "empty").string() + "/", "--out");
  put(e.path() / "summary.json", "{}");
  e.commit();
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "summary.json"));
}

// Without a commit (an exception, a failed run) the scratch folder goes and the
// target keeps what it held.
TEST_F(OutputFolderTest, WithoutACommitTheTargetIsUntouched) {
  const fs::path target = dir_ / "out";
  put(target / "compare.json", "previous");
  fs::path scratch;
  try {
    OutputFolder f(target, "--out");
    scratch = f.path();
    put(f.path() / "compare.json", "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(scratch.empty());
  EXPECT_FALSE(fs::exists(scratch));
  EXPECT_EQ(slurp(target / "compare.json"), "previous");
  EXPECT_TRUE(hidden(dir_).empty());
}

// A folder with files afada did not write is never deleted: refused before any
// work, by the option's name, and nothing is made.
TEST_F(OutputFolderTest, RefusesWhatItWouldWronglyReplace) {
  const auto refused = [&](const fs::path& target, const std::string& says) {
    try {
      OutputFolder f(target, "--out");
      ADD_FAILURE() << target << " was taken";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--out"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  put(dir_ / "mine" / "thesis.tex", "months of work");
  refused(dir_ / "mine", "holds files that afada did not write");
  EXPECT_EQ(slurp(dir_ / "mine" / "thesis.tex"), "months of work");
  put(dir_ / "file", "x");
  refused(dir_ / "file", "is a file");
  refused(dir_ / "file" / "out", "is not a folder");
  refused(fs::current_path(), "holds the current folder");
  refused("/", "cannot be replaced as a whole");
  EXPECT_TRUE(hidden(dir_).empty());
  // An input inside the target would go with the folder.
  put(dir_ / "run" / "metrics.json", "{}");
  put(dir_ / "run" / "s.yaml", "map: x.map\n");
  OutputFolder f(dir_ / "run", "--out");
  EXPECT_THROW(f.refuse_input_inside(dir_ / "run" / "s.yaml", "the scenario"), InputError);
  EXPECT_NO_THROW(f.refuse_input_inside(dir_ / "runs.yaml", "the scenario"));
}

}  // namespace
}  // namespace afada
