// `afada experiment paper|loss|merge` as a user runs it, on small runs: the rows of
// trials.csv and their seeds, byte-identical outputs whatever --jobs, shards merged
// equal to the whole run, the summary's U and P recomputed from the rows by the
// Mann–Whitney code, a row reproduced alone (and by `afada run`), the error paths;
// and the box-plot statistics, the CSV round trip and the seed rule directly.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "experiments/paper_experiment.hpp"
#include "stats/box_plot.hpp"
#include "stats/mann_whitney.hpp"
#include "stats/wilcoxon_signed_rank.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::cells_of;
using testing::CliResult;
using testing::slurp;

const std::string kScenarios = std::string(AFADA_SOURCE_DIR) + "/scenarios";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

nlohmann::json summary_without_wall_clock(const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
  j.erase("wall_clock");
  return j;
}

class PaperExperiment : public testing::CliTest {
 protected:
  // A small run of every field and both q: 3 x 2 x 2 x reps trials.
  CliResult paper(const std::string& out, const std::string& extra = "", int reps = 3) {
    return afada("experiment paper --scenarios " + kScenarios + " --reps " + std::to_string(reps) + " -q --out " +
                 (dir_ / out).string() + " " + extra);
  }

  // Every output of two runs is the same, byte for byte (summary.json but for its
  // wall clock).
  void expect_same_outputs(const std::string& a, const std::string& b) {
    for (const char* f :
         {"trials.csv", "summary.md", "steps-simple-loop.svg", "steps-two-bridge.svg", "steps-two-loop.svg"}) {
      ASSERT_TRUE(fs::exists(dir_ / a / f)) << a << "/" << f;
      EXPECT_EQ(slurp(dir_ / a / f), slurp(dir_ / b / f)) << f;
    }
    EXPECT_EQ(summary_without_wall_clock(dir_ / a).dump(), summary_without_wall_clock(dir_ / b).dump());
  }
};

TEST_F(PaperExperiment, HelpMentionsTheOptions) {
  const CliResult r = afada("experiment paper --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt :
       {"--out", "--reps", "--jobs", "--backend", "--loss", "--shard", "--move-time", "--only", "--seed", "--quiet"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find("--worker-trials"), std::string::npos) << "an internal option shows";
  EXPECT_EQ(afada("experiment merge --help").exit_code, 0);
  EXPECT_EQ(afada("experiment loss --help").exit_code, 0);
  EXPECT_EQ(afada("experiment --help").exit_code, 0);
}

TEST_F(PaperExperiment, TrialsCsvHasOneRowPerTrialInPlanOrderWithSharedSeeds) {
  const CliResult r = paper("o", "--fields simple-loop,two-loop --jobs 1", 2);
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto lines = lines_of(slurp(dir_ / "o" / "trials.csv"));
  ASSERT_EQ(lines.size(), 1U + 2 * 2 * 2 * 2);
  EXPECT_EQ(
      lines[0],
      "index,field,q,method,rep,seed,backend,loss,move_time_s,timeout_s,suspect_after_s,done,steps,sim_time_s,"
      "warmup_s,failures,violations,optimal,lost_detour,lost_approach,lost_new_failure,lost_stale,lost_disconnected,"
      "lost_other,wait_s,wait_disconnected_s");
  std::map<std::string, std::string> seed_of;  // field/q/rep -> seed
  std::set<std::string> seeds;
  std::size_t index = 0;
  const std::vector<std::string> fields = {"simple-loop", "two-loop"};
  const std::vector<std::string> qs = {"0.05", "0.01"};
  const std::vector<std::string> methods = {"afada", "self_nav"};
  const std::vector<std::string> reps = {"1", "2"};
  for (const std::string& field : fields) {
    for (const std::string& q : qs) {
      for (const std::string& method : methods) {
        for (const std::string& rep : reps) {
          const auto c = cells_of(lines[1 + index]);
          ASSERT_EQ(c.size(), 26U) << lines[1 + index];
          EXPECT_EQ(c[0], std::to_string(index));
          EXPECT_EQ(c[1], field);
          EXPECT_EQ(c[2], q);
          EXPECT_EQ(c[3], method);
          EXPECT_EQ(c[4], rep);
          EXPECT_EQ(c[6], "grid");
          EXPECT_EQ(c[7], "0");
          EXPECT_EQ(c[8], "1");
          EXPECT_EQ(c[9], "") << "the scenario's timeout";
          EXPECT_EQ(c[10], "0") << "suspicion off by default";
          EXPECT_EQ(c[11], "true") << "a trial failed without message loss: " << lines[1 + index];
          EXPECT_EQ(c[16], "0") << "a safety violation: " << lines[1 + index];
          EXPECT_EQ(std::stoull(c[12]) % 2, 0U) << "round trips on a grid take an even number of steps";
          std::uint64_t lost = 0;
          for (std::size_t k = 18; k <= 23; ++k) lost += std::stoull(c[k]);
          EXPECT_EQ(std::stoull(c[17]) + lost, std::stoull(c[12])) << "optimum + steps lost: " << lines[1 + index];
          const std::string key = field + "/" + q + "/" + rep;
          if (method == "afada") {
            seed_of[key] = c[5];
            EXPECT_TRUE(seeds.insert(c[5]).second) << "seed repeated: " << c[5];
          } else {
            EXPECT_EQ(c[5], seed_of[key]) << "self-nav must face AFADA's failure process";
          }
          EXPECT_EQ(std::stoull(c[5]), trial_seed(1, field, std::stod(q), std::stoul(rep)));
          ++index;
        }
      }
    }
  }
  for (const char* f : {"summary.json", "summary.md", "steps-simple-loop.svg", "steps-two-loop.svg"}) {
    EXPECT_TRUE(fs::exists(dir_ / "o" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o" / "steps-two-bridge.svg"));
}

TEST_F(PaperExperiment, OutputsAreByteIdenticalWhateverTheJobs) {
  ASSERT_EQ(paper("j1", "--jobs 1").exit_code, 0);
  ASSERT_EQ(paper("j2", "--jobs 2").exit_code, 0);
  ASSERT_EQ(paper("j2-again", "--jobs 2").exit_code, 0);
  expect_same_outputs("j1", "j2");
  expect_same_outputs("j1", "j2-again");
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "j2" / "summary.json"));
  EXPECT_EQ(s["wall_clock"]["jobs"], 2);
  EXPECT_EQ(s["parameters"]["master_seed"], 1);
  EXPECT_EQ(s["parameters"]["reps"], 3);
}

TEST_F(PaperExperiment, ShardsMergedEqualTheWholeRun) {
  ASSERT_EQ(paper("whole").exit_code, 0);
  ASSERT_EQ(paper("s1", "--shard 1/2").exit_code, 0);
  ASSERT_EQ(paper("s2", "--shard 2/2").exit_code, 0);
  // Shard I of N holds the trials with index % N == I - 1.
  for (const auto& [dir, parity] : {std::pair{"s1", 0U}, std::pair{"s2", 1U}}) {
    const auto lines = lines_of(slurp(dir_ / dir / "trials.csv"));
    ASSERT_EQ(lines.size(), 1U + 18);
    for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(std::stoul(cells_of(lines[i])[0]) % 2, parity);
  }
  const CliResult m = afada("experiment merge -q " + (dir_ / "s2").string() + " " + (dir_ / "s1").string() + " --out " +
                            (dir_ / "merged").string());
  ASSERT_EQ(m.exit_code, 0) << m.output();
  expect_same_outputs("whole", "merged");
  // And three shards, given in any order.
  for (const char* s : {"1/3", "2/3", "3/3"}) {
    ASSERT_EQ(paper(std::string("t") + s[0], std::string("--shard ") + s).exit_code, 0);
  }
  ASSERT_EQ(afada("experiment merge -q " + (dir_ / "t3").string() + " " + (dir_ / "t1").string() + " " +
                  (dir_ / "t2").string() + " --out " + (dir_ / "merged3").string())
                .exit_code,
            0);
  expect_same_outputs("whole", "merged3");
}

TEST_F(PaperExperiment, MergeRefusesShardsThatDoNotMakeOneRun) {
  ASSERT_EQ(paper("a1", "--shard 1/2").exit_code, 0);
  ASSERT_EQ(paper("a2", "--shard 2/2").exit_code, 0);
  ASSERT_EQ(paper("b2", "--shard 2/2 --seed 7").exit_code, 0);
  ASSERT_EQ(paper("c3", "--shard 2/3").exit_code, 0);
  const fs::path out = dir_ / "merged";
  auto merge = [&](const std::string& dirs) {
    std::ostringstream args;
    args << "experiment merge";
    for (const std::string& d : cells_of(dirs)) args << ' ' << (dir_ / d).string();
    args << " --out " << out.string();
    return afada(args.str());
  };
  const struct {
    const char* dirs;
    const char* says;
  } cases[] = {{"a1,b2", "parameters.master_seed differ"},
               {"a1", "shard 2/2 is missing"},
               {"a1,a1", "given twice"},
               {"a1,c3", "not shards of one split"}};
  for (const auto& c : cases) {
    const CliResult r = merge(c.dirs);
    EXPECT_EQ(r.exit_code, 2) << c.dirs << "\n" << r.output();
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.dirs << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.dirs;
  }
  // A row removed, or one that does not belong to its shard.
  fs::copy(dir_ / "a2", dir_ / "d2", fs::copy_options::recursive);
  auto lines = lines_of(slurp(dir_ / "a2" / "trials.csv"));
  std::string cut;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) cut += lines[i] + "\n";
  std::ofstream(dir_ / "d2" / "trials.csv", std::ios::trunc) << cut;
  const CliResult missing = merge("a1,d2");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("is missing from shard 2/2"), std::string::npos) << missing.err;
  std::ofstream(dir_ / "d2" / "trials.csv", std::ios::trunc)
      << slurp(dir_ / "a2" / "trials.csv") << lines_of(slurp(dir_ / "a1" / "trials.csv"))[1] << "\n";
  const CliResult foreign = merge("a1,d2");
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find("does not belong to shard 2/2"), std::string::npos) << foreign.err;
  EXPECT_FALSE(fs::exists(out));
  const CliResult not_a_run = merge("");
  EXPECT_EQ(not_a_run.exit_code, 2);
}

// The merged outputs may not land in one of the shards they are read from (its
// trials.csv and summary.json would be overwritten), however the folder is written.
TEST_F(PaperExperiment, MergeRefusesToWriteIntoOneOfItsShards) {
  ASSERT_EQ(paper("m1", "--shard 1/2", 1).exit_code, 0);
  ASSERT_EQ(paper("m2", "--shard 2/2", 1).exit_code, 0);
  const std::string before = slurp(dir_ / "m1" / "trials.csv");
  for (const std::string& out :
       {(dir_ / "m1").string(), (dir_ / "m1").string() + "/", (dir_ / "m2" / ".." / "m1").string()}) {
    const CliResult r =
        afada("experiment merge -q " + (dir_ / "m1").string() + " " + (dir_ / "m2").string() + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << out << "\n" << r.output();
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is one of the shards"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(dir_ / "m1" / "trials.csv"), before);
  }
}

// A comma list with nothing in it is refused by the option's name, and the next
// word on the command line is not taken for a value.
TEST_F(PaperExperiment, AnEmptyListIsRefusedByName) {
  for (const char* option : {"--loss", "--q", "--move-time"}) {
    for (const char* value : {",", "0.1,", ",0.1", "0.1,,0.2", "''"}) {
      const CliResult r =
          afada(std::string("experiment loss ") + option + " " + value + " -q --out " + (dir_ / "o").string());
      EXPECT_EQ(r.exit_code, 2) << option << " " << value << "\n" << r.output();
      EXPECT_NE(r.err.find(std::string(option) + ": '"), std::string::npos) << option << " " << value << "\n" << r.err;
      EXPECT_NE(r.err.find("separated by commas"), std::string::npos) << option << " " << value << "\n" << r.err;
      EXPECT_EQ(r.err.find("Value -q"), std::string::npos) << option << " " << value << "\n" << r.err;
      EXPECT_EQ(r.err.find("'-q'"), std::string::npos) << option << " " << value << "\n" << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "o"));
    }
  }
}

TEST_F(PaperExperiment, SummaryStatisticsAreMannWhitneyOfTheRows) {
  // A long move time so that failures happen and the two methods differ.
  ASSERT_EQ(paper("o", "--move-time 5", 8).exit_code, 0);
  const std::vector<TrialResult> rows =
      parse_trials_csv(slurp(dir_ / "o" / "trials.csv"), (dir_ / "o" / "trials.csv").string());
  ASSERT_EQ(rows.size(), 3U * 2 * 2 * 8);
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "o" / "summary.json"));
  ASSERT_EQ(s["conditions"].size(), 6U);
  bool some_differ = false;
  for (const auto& c : s["conditions"]) {
    std::vector<double> a;
    std::vector<double> b;
    std::map<std::size_t, double> a_by_rep, b_by_rep;
    std::size_t failed_a = 0;
    for (const TrialResult& r : rows) {
      if (r.spec.field != c["field"] || r.spec.q != c["q"].get<double>()) continue;
      const bool afada = r.spec.method == Controller::Afada;
      std::vector<double>& into = afada ? a : b;
      if (r.done) into.push_back(static_cast<double>(r.steps));
      if (r.done) (afada ? a_by_rep : b_by_rep)[r.spec.rep] = static_cast<double>(r.steps);
      if (!r.done && afada) ++failed_a;
    }
    // The paired test: the differences of the reps both finished.
    std::vector<double> differences;
    for (const auto& [rep, steps] : a_by_rep) {
      if (b_by_rep.count(rep) > 0) differences.push_back(steps - b_by_rep[rep]);
    }
    const SignedRankResult w = wilcoxon_signed_rank(differences);
    const auto& paired = c["paired"]["wilcoxon_signed_rank"];
    EXPECT_DOUBLE_EQ(paired["w_plus"].get<double>(), w.w_plus);
    EXPECT_DOUBLE_EQ(paired["p"].get<double>(), w.p);
    EXPECT_DOUBLE_EQ(paired["p_one_tailed_afada_fewer"].get<double>(), signed_rank_p_lower(w));
    const MannWhitneyResult m = mann_whitney_u(a, b);
    EXPECT_DOUBLE_EQ(c["mann_whitney"]["u"].get<double>(), m.u);
    EXPECT_DOUBLE_EQ(c["mann_whitney"]["p"].get<double>(), m.p);
    EXPECT_EQ(c["mann_whitney"]["n1"].get<std::size_t>(), m.n1);
    EXPECT_EQ(c["mann_whitney"]["n2"].get<std::size_t>(), m.n2);
    EXPECT_DOUBLE_EQ(c["afada"]["median"].get<double>(), m.median1);
    EXPECT_DOUBLE_EQ(c["self_nav"]["median"].get<double>(), m.median2);
    EXPECT_EQ(c["afada"]["failed"].get<std::size_t>(), failed_a);
    some_differ = some_differ || m.u1 != static_cast<double>(m.n1 * m.n2) / 2.0;
  }
  EXPECT_TRUE(some_differ) << "with 5 s moves the methods should differ somewhere";
}

TEST_F(PaperExperiment, ARowIsReproducedAloneFromItsSeed) {
  ASSERT_EQ(paper("o", "--move-time 5").exit_code, 0);
  const auto lines = lines_of(slurp(dir_ / "o" / "trials.csv"));
  // The rows with the most failures and the most steps, and the first.
  std::size_t most_failures = 1;
  std::size_t most_steps = 1;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (std::stoul(cells_of(lines[i])[15]) > std::stoul(cells_of(lines[most_failures])[15])) most_failures = i;
    if (std::stoul(cells_of(lines[i])[12]) > std::stoul(cells_of(lines[most_steps])[12])) most_steps = i;
  }
  ASSERT_GT(std::stoul(cells_of(lines[most_failures])[15]), 0U) << "no trial saw a failure";
  for (std::size_t line : {std::size_t{1}, most_failures, most_steps}) {
    const std::string row = cells_of(lines[line])[0];
    const std::string out = "only-" + row;
    ASSERT_EQ(paper(out, "--move-time 5 --only " + row).exit_code, 0);
    const auto alone = lines_of(slurp(dir_ / out / "trials.csv"));
    ASSERT_EQ(alone.size(), 2U);
    EXPECT_EQ(alone[1], lines[line]);
    const nlohmann::json metrics = nlohmann::json::parse(slurp(dir_ / out / "metrics.json"));
    EXPECT_EQ(std::to_string(metrics["sum_of_steps"].get<std::uint64_t>()), cells_of(lines[line])[12]);
    EXPECT_TRUE(fs::exists(dir_ / out / "moves.csv"));
  }
}

TEST_F(PaperExperiment, AnAfadaRowAtTheScenarioDefaultsIsAnAfadaRunWithItsSeed) {
  // Row 0: simple-loop, q 0.05 (the scenario's), afada, loss 0, 1 s moves, 3600 s.
  ASSERT_EQ(paper("o", "--fields simple-loop", 1).exit_code, 0);
  const auto row = cells_of(lines_of(slurp(dir_ / "o" / "trials.csv"))[1]);
  const CliResult r = afada("run " + kScenarios + "/paper-simple-loop.yaml --backend grid -q --seed " + row[5] +
                            " --out " + (dir_ / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const nlohmann::json metrics = nlohmann::json::parse(slurp(dir_ / "run" / "metrics.json"));
  EXPECT_EQ(std::to_string(metrics["sum_of_steps"].get<std::uint64_t>()), row[12]);
}

TEST_F(PaperExperiment, SelfNavIgnoresMessageLossAndFacesTheSameFailures) {
  const CliResult r =
      afada("experiment loss -q --scenarios " + kScenarios +
            " --fields two-bridge --q 0.01 --reps 4 --move-time 3 --loss 0,0.2 --out " + (dir_ / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto rows = parse_trials_csv(slurp(dir_ / "o" / "trials.csv"), "trials.csv");
  ASSERT_EQ(rows.size(), 2U * 2 * 4);
  std::map<std::size_t, std::uint64_t> self_nav_steps;  // rep -> steps at loss 0
  for (const TrialResult& t : rows) {
    if (t.spec.method != Controller::SelfNav) continue;
    if (t.spec.loss == 0.0) {
      self_nav_steps[t.spec.rep] = t.steps;
    } else {
      EXPECT_EQ(t.steps, self_nav_steps.at(t.spec.rep)) << "rep " << t.spec.rep;
    }
  }
  const std::string md = slurp(dir_ / "o" / "summary.md");
  EXPECT_NE(md.find("| loss |"), std::string::npos) << md;
  EXPECT_NE(md.find("# afada experiment loss"), std::string::npos) << md;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "o" / "summary.json"));
  EXPECT_EQ(s["parameters"]["loss"], nlohmann::json::array({0.0, 0.2}));
  EXPECT_EQ(s["parameters"]["fields"][0]["effective"]["protocol"]["random_choice"], 0.5);
  EXPECT_EQ(s["totals"]["afada_failed"], 0) << "the robust protocol should finish under 20 % loss";
}

TEST_F(PaperExperiment, RandomChoiceIsOverriddenAndRecorded) {
  ASSERT_EQ(paper("o", "--fields two-loop --random-choice 0", 1).exit_code, 0);
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "o" / "summary.json"));
  EXPECT_EQ(s["parameters"]["fields"][0]["effective"]["protocol"]["random_choice"], 0.0);
}

TEST_F(PaperExperiment, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = dir_ / "o";
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"--reps 0", "--reps"},
      {"--shard 0/2", "not a shard"},
      {"--shard 3/2", "not a shard"},
      {"--shard 1/0", "not a shard"},
      {"--shard one", "not a shard"},
      {"--fields simple-loop,nowhere", "unknown field 'nowhere'"},
      {"--backend sumo --move-time 2", "--move-time"},
      {"--only 100000", "no trial 100000"},
      {"--q 0.05,0.05", "given twice"},
      {"--loss 1.5", "--loss"},
      {"--shard 1/2 --only 3", "excludes"},
      {"--backend cars", "--backend"},
      {"--max-memory 1K", "more than the limit of 1.0 kB (--max-memory)"},
      {"--max-memory lots", "--max-memory"},
  };
  for (const auto& c : cases) {
    const CliResult r = paper("o", c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output();
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  EXPECT_EQ(afada("experiment paper --reps 1").exit_code, 2);  // no --out
  EXPECT_EQ(afada("experiment").exit_code, 2);
  const CliResult merge_nothing = afada("experiment merge " + dir_.string() + " --out " + out.string());
  EXPECT_EQ(merge_nothing.exit_code, 2);
  EXPECT_NE(merge_nothing.err.find("summary.json"), std::string::npos) << merge_nothing.err;
  EXPECT_FALSE(fs::exists(out));
}

// The routing's memory estimate holds each field's map to --max-memory before any
// trial, as in `afada run`: the refusal names the field's file and the limit.
TEST_F(PaperExperiment, MaxMemoryRefusesAFieldBeforeAnyTrial) {
  const CliResult r = paper("o", "--fields two-loop --max-memory 2K", 1);
  EXPECT_EQ(r.exit_code, 2) << r.output();
  EXPECT_NE(r.err.find("paper-two-loop.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("takes about 3.4 kB (every cell keeps tables of 2 bytes per slot), more than the limit of 2.0 "
                       "kB (--max-memory)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  const CliResult ok = paper("o", "--fields two-loop --max-memory 64M", 1);
  EXPECT_EQ(ok.exit_code, 0) << ok.output();
  EXPECT_TRUE(fs::exists(dir_ / "o" / "summary.json"));
}

TEST_F(PaperExperiment, SumoTrialsInChildProcessesEqualOneProcess) {
  const std::string args = "--backend sumo --fields simple-loop --q 0.01";
  ASSERT_EQ(paper("p1", args + " --jobs 1", 2).exit_code, 0);
  const CliResult r = paper("p2", args + " --jobs 2", 2);
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_EQ(slurp(dir_ / "p1" / "trials.csv"), slurp(dir_ / "p2" / "trials.csv"));
  EXPECT_EQ(slurp(dir_ / "p1" / "summary.md"), slurp(dir_ / "p2" / "summary.md"));
  EXPECT_EQ(summary_without_wall_clock(dir_ / "p1").dump(), summary_without_wall_clock(dir_ / "p2").dump());
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "p2" / "summary.json"));
  EXPECT_EQ(s["wall_clock"]["processes"], 2);
  const auto lines = lines_of(slurp(dir_ / "p2" / "trials.csv"));
  ASSERT_EQ(lines.size(), 5U);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto c = cells_of(lines[i]);
    EXPECT_EQ(c[6], "sumo");
    EXPECT_EQ(c[8], "") << "SUMO decides its own move times";
    EXPECT_EQ(c[11], "true") << lines[i];
  }
}

TEST(BoxPlot, QuartilesAreType7AndOutliersLieBeyondTheWhiskers) {
  const BoxStats b = box_stats({1, 2, 3, 4, 5, 6, 7, 8, 9, 100});
  EXPECT_DOUBLE_EQ(b.q1, 3.25);  // R: quantile(c(1:9, 100), 0.25)
  EXPECT_DOUBLE_EQ(b.median, 5.5);
  EXPECT_DOUBLE_EQ(b.q3, 7.75);
  EXPECT_DOUBLE_EQ(b.whisker_low, 1);
  EXPECT_DOUBLE_EQ(b.whisker_high, 9);
  ASSERT_EQ(b.outliers.size(), 1U);
  EXPECT_DOUBLE_EQ(b.outliers[0], 100);
  const BoxStats one = box_stats({24});
  EXPECT_DOUBLE_EQ(one.q1, 24);
  EXPECT_DOUBLE_EQ(one.q3, 24);
  EXPECT_THROW(box_stats({}), std::invalid_argument);
}

TEST(BoxPlot, TheSameDataGiveTheSameSvg) {
  BoxPlotSpec spec{
      "a <title> & more",
      "steps",
      {{"q = 0.05", {{"AFADA", "#4c72b0", {24, 26, 30}, "n=3"}, {"self-nav", "#dd8452", {}, "n=0, 3 failed"}}}}};
  const std::string svg = box_plot_svg(spec);
  EXPECT_EQ(svg, box_plot_svg(spec));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0U);
  EXPECT_NE(svg.find("a &lt;title&gt; &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("n=0, 3 failed"), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
}

TEST_F(PaperExperiment, SuspicionAndTimeoutAreSweptAndRecorded) {
  const CliResult r = paper("o", "--fields two-loop --q 0.01 --timeout 5 --suspect-after 0,2.5", 2);
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const auto rows = parse_trials_csv(slurp(dir_ / "o" / "trials.csv"), "trials.csv");
  ASSERT_EQ(rows.size(), 2U * 2 * 2);
  for (const TrialResult& t : rows) {
    EXPECT_EQ(t.spec.timeout_s, 5.0);
    EXPECT_TRUE(t.done);
    EXPECT_EQ(t.attribution.optimal_steps + t.attribution.lost(), t.steps) << t.spec.index;
  }
  EXPECT_EQ(rows[0].spec.suspect_after_s, 0.0);
  EXPECT_EQ(rows[4].spec.suspect_after_s, 2.5);
  EXPECT_EQ(rows[0].spec.seed, rows[4].spec.seed) << "both detections face the same failures";
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "o" / "summary.json"));
  EXPECT_EQ(s["parameters"]["suspect_after_s"], nlohmann::json::array({0.0, 2.5}));
  EXPECT_EQ(s["conditions"][1]["suspect_after_s"], 2.5);
  EXPECT_TRUE(s["conditions"][0]["afada"].contains("lost_mean"));
  const std::string md = slurp(dir_ / "o" / "summary.md");
  EXPECT_NE(md.find("| suspect after (s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("Where the steps above the optimum went"), std::string::npos) << md;
}

TEST_F(PaperExperiment, BadDetectionTimingIsRefusedByOptionBeforeAnythingIsWritten) {
  const struct {
    const char* args;
    const char* option;
  } cases[] = {{"--suspect-after 1.5", "--suspect-after"},  // a live neighbour is silent up to 2 s
               {"--suspect-after 10", "--suspect-after"},   // not below the timeout
               {"--timeout 2", "--timeout"},                // not above the heartbeat period
               {"--timeout 5 --suspect-after 6", "--suspect-after"}};
  for (const auto& c : cases) {
    const CliResult r = paper("bad", std::string("--fields two-loop ") + c.args, 1);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output();
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << c.args;
  }
}

TEST_F(PaperExperiment, NamedFieldSetsExpandAndSensitivityDrawsHeatMaps) {
  EXPECT_EQ(expand_field_sets({"revisited"}),
            (std::vector<std::string>{"simple-loop-revisited", "two-bridge-revisited", "two-loop"}));
  EXPECT_EQ(expand_field_sets({"paper", "simple-loop-revisited"}),
            (std::vector<std::string>{"simple-loop", "two-bridge", "two-loop", "simple-loop-revisited"}));
  const CliResult r = afada("experiment sensitivity -q --scenarios " + kScenarios +
                            " --fields two-bridge-revisited --reps 2 --move-time 1,5 --timeout 5,10 --out " +
                            (dir_ / "s").string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  const std::string svg = slurp(dir_ / "s" / "advantage-two-bridge-revisited.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("heartbeat timeout (s)"), std::string::npos);
  EXPECT_EQ(lines_of(slurp(dir_ / "s" / "trials.csv")).size(), 1U + 2 * 2 * 2 * 2 * 2);
  EXPECT_NE(paper("dup", "--fields paper,two-loop", 1).err.find("given twice"), std::string::npos);
}

TEST(TrialsCsv, ReadsBackToTheSameBytesAndNamesTheBadLine) {
  ExperimentParams p;
  p.fields = {"simple-loop"};
  p.reps = 2;
  std::vector<TrialResult> rows;
  for (const TrialSpec& t : plan_trials(p)) {
    TrialResult r;
    r.spec = t;
    r.done = t.rep == 1;
    r.steps = 24 + 2 * t.index;
    r.sim_time_s = 30.256099999999996 + static_cast<double>(t.index);
    r.warmup_s = 18;
    r.attribution = {24, r.steps, 2, 0, 4, 0, 2 * t.index, 0, 1.25, 0.5};
    rows.push_back(r);
  }
  const std::string csv = trials_csv(rows, "grid");
  EXPECT_EQ(trials_csv(parse_trials_csv(csv, "t.csv"), "grid"), csv);
  try {
    parse_trials_csv(csv + "8,simple-loop,0.05,afada,1,1,grid,0,1,,0,maybe,24,1,1,0,0,24,0,0,0,0,0,0,0,0\n", "t.csv");
    FAIL() << "a bad done value was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), static_cast<int>(rows.size()) + 2);
    EXPECT_NE(std::string(e.what()).find("done"), std::string::npos) << e.what();
  }
}

TEST(TrialSeeds, DependOnFieldQAndRepOnly) {
  EXPECT_EQ(trial_seed(1, "two-loop", 0.01, 3), trial_seed(1, "two-loop", 0.01, 3));
  EXPECT_NE(trial_seed(1, "two-loop", 0.01, 3), trial_seed(1, "two-loop", 0.01, 4));
  EXPECT_NE(trial_seed(1, "two-loop", 0.01, 3), trial_seed(1, "two-loop", 0.05, 3));
  EXPECT_NE(trial_seed(1, "two-loop", 0.01, 3), trial_seed(1, "two-bridge", 0.01, 3));
  EXPECT_NE(trial_seed(1, "two-loop", 0.01, 3), trial_seed(2, "two-loop", 0.01, 3));
  EXPECT_LT(trial_seed(1, "two-loop", 0.01, 3), std::uint64_t{1} << 48U);
  ExperimentParams p;
  p.losses = {0.0, 0.1};
  p.move_times_s = {1.0, 2.0};
  p.reps = 2;
  const auto plan = plan_trials(p);
  ASSERT_EQ(plan.size(), 3U * 2 * 2 * 2 * 2 * 2);
  for (const TrialSpec& t : plan) EXPECT_EQ(t.seed, trial_seed(1, t.field, t.q, t.rep)) << t.index;
}

}  // namespace
}  // namespace afada

