#include "app/experiment_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "app/progress.hpp"
#include "app/sumo_worlds.hpp"
#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "experiments/experiment_run.hpp"
#include "experiments/paper_experiment.hpp"
#include "experiments/paper_merge.hpp"

namespace afada {

namespace {

namespace fs = std::filesystem;

unsigned hardware_jobs() { return std::max(1U, std::thread::hardware_concurrency()); }

struct ExperimentOptions {
  ExperimentParams params;
  std::string out_dir;
  unsigned jobs = hardware_jobs();
  std::string shard;
  TrialChoice choice;  // --only and the hidden --worker-trials (a child process's trials, SUMO with --jobs > 1)
  bool move_time_given = false;
  bool quiet = false;
};

// Options that take a list: one word, the numbers separated by commas.
void add_list_arg(std::vector<std::string>& a, const char* option, const std::vector<double>& v) {
  a.emplace_back(option);
  a.push_back(join_numbers(v));
}

// The command line of a child process running `trials` of the same experiment.
std::vector<std::string> worker_args(const ExperimentOptions& o, const fs::path& dir,
                                     const std::vector<std::size_t>& trials) {
  const ExperimentParams& p = o.params;
  std::string fields, list;
  for (const std::string& f : p.fields) fields += (fields.empty() ? "" : ",") + f;
  for (std::size_t t : trials) list += (list.empty() ? "" : ",") + std::to_string(t);
  std::vector<std::string> a = {"afada",
                                "experiment",
                                p.command,
                                "--out",
                                dir.string(),
                                "--reps",
                                std::to_string(p.reps),
                                "--backend",
                                p.backend,
                                "--seed",
                                std::to_string(p.master_seed),
                                "--time-limit",
                                fmt::format("{}", p.time_limit_s),
                                "--scenarios",
                                p.scenario_dir.string(),
                                "--fields",
                                fields};
  add_list_arg(a, "--q", p.qs);
  add_list_arg(a, "--loss", p.losses);
  for (const char* w : {"--jobs", "1", "-q", "--worker-trials"}) a.emplace_back(w);
  a.push_back(list);
  if (!p.move_times_s.empty()) add_list_arg(a, "--move-time", p.move_times_s);
  if (!p.timeouts_s.empty()) add_list_arg(a, "--timeout", p.timeouts_s);
  add_list_arg(a, "--suspect-after", p.suspect_after_s);
  if (p.max_memory.given) {  // the machine's memory is the worker's default too
    a.emplace_back("--max-memory");
    a.push_back(std::to_string(p.max_memory.bytes));
  }
  if (p.random_choice) {
    a.emplace_back("--random-choice");
    a.push_back(fmt::format("{}", *p.random_choice));
  }
  return a;
}

void print_only(const ExperimentOptions& o, const TrialResult& r, const fs::path& shown) {
  const TrialSpec& t = r.spec;
  std::cout << fmt::format("afada experiment {} --only {}: {}, q {}, loss {}, {}, rep {}, seed {}\n", o.params.command,
                           t.index, t.field, t.q, t.loss, controller_name(t.method), t.rep, t.seed);
  std::cout << fmt::format("  {}, {} steps, {} s simulated after a warm-up of {} s, {} cell failures\n",
                           r.done ? "done" : "NOT done (failed)", r.steps, r.sim_time_s, r.warmup_s, r.failures);
  std::cout << fmt::format("  wrote {}, metrics.json and moves.csv\n", (shown / "trials.csv").string());
}

void print_summary(const ExperimentOutputs& outputs, const fs::path& dir, double wall_s, std::size_t trials) {
  std::cout << fmt::format("afada {} ({} trials, wall {:.1f} s)\n", outputs.summary["command"].get<std::string>(),
                           trials, wall_s);
  std::size_t start = 0;
  while (start < outputs.summary_md.size()) {
    const std::size_t nl = outputs.summary_md.find('\n', start);
    const std::string line = outputs.summary_md.substr(start, nl - start);
    if (line.rfind("| ", 0) == 0 || line.rfind("Safety", 0) == 0) std::cout << "  " << line << '\n';
    start = nl + 1;
  }
  std::cout << fmt::format("  wrote {}: trials.csv, summary.json, summary.md and {} box plots\n", dir.string(),
                           outputs.plots.size());
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The whole experiment (or a shard): the trials, then the outputs.
int run_all(const ExperimentOptions& o, const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& mine,
            TrialRunner runner, OutputFolder& folder, const fs::path& scratch,
            std::chrono::steady_clock::time_point wall_start) {
  const ExperimentParams& p = o.params;
  const nlohmann::ordered_json parameters = parameters_json(p, fields, runner.make_world);
  TrialRows rows;
  {
    const ProgressLine line(o.quiet);
    std::size_t finished = 0, failed = 0;
    runner.on_done = [&](const TrialResult& r) {
      ++finished;
      failed += r.done ? 0 : 1;
      line.note(fmt::format("trials {}/{} done, {} failed", finished, mine.size(), failed));
    };
    rows = run_chosen_trials(fields, mine, p, runner, scratch);
  }
  const ExperimentOutputs outputs = experiment_outputs(parameters, p, rows.rows);
  const double wall_s = seconds_since(wall_start);
  write_experiment_outputs(folder, outputs,
                           {{"total_s", wall_s},
                            {"jobs", o.jobs},
                            {"processes", rows.processes},
                            {"trials_per_s", static_cast<double>(rows.rows.size()) / wall_s}});
  if (!o.quiet) print_summary(outputs, o.out_dir, wall_s, rows.rows.size());
  return 0;
}

int run_experiment(ExperimentOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  ExperimentParams& p = o.params;
  check_experiment_params(p, o.move_time_given);
  if (!o.shard.empty()) p.shard = parse_shard(o.shard, "--shard");
  if (p.backend == "sumo") p.backend_details = sumo_details();
  const std::vector<FieldScenario> fields = load_fields(p);
  o.choice.shard = p.shard;
  const std::vector<TrialSpec> mine = chosen_trials(plan_trials(p), o.choice);
  // The outputs go into a scratch folder beside --out, put in its place when
  // complete (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  std::optional<ScratchDir> scratch;
  TrialRunner runner;
  runner.jobs = o.jobs;
  if (p.backend == "sumo") {
    scratch.emplace(fs::temp_directory_path(), "afada-experiment-");
    runner.make_world = experiment_world_maker(scratch->path(), o.choice.worker_trials.empty());
  }
  if (o.choice.only) {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.name == mine[0].field; });
    const TrialResult r = run_only_trial(*it, mine[0], p, runner.make_world, folder);
    if (!o.quiet) print_only(o, r, folder.target());
    return 0;
  }
  if (!o.choice.worker_trials.empty()) {  // a child: rows only, and a line per trial for the parent's progress
    const auto tell_parent = [](const TrialResult& r) { std::cout << worker_done_line(r) << std::endl; };
    run_worker_trials(fields, mine, p, runner.make_world, tell_parent, folder);
    return 0;
  }
  runner.worker_argv = [&o](const fs::path& dir, const std::vector<std::size_t>& trials) {
    return worker_args(o, dir, trials);
  };
  return run_all(o, fields, mine, runner, folder, scratch ? scratch->path() : fs::path(), wall_start);
}

int run_merge(const MergeOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  // Writing into a shard would overwrite the files it is read from.
  for (const std::string& d : o.dirs) {
    std::error_code ec;
    if (fs::equivalent(o.out_dir, d, ec)) {
      throw InputError("--out", 0,
                       fmt::format("{} is one of the shards it merges (its trials.csv and summary.json would be "
                                   "overwritten): write the merged outputs to another folder",
                                   o.out_dir));
    }
  }
  std::vector<ShardOutput> shards;
  for (const std::string& d : o.dirs) shards.push_back(read_shard(d));
  const MergedShards m = merge_shards(shards);
  OutputFolder folder(o.out_dir, "--out");
  for (const std::string& d : o.dirs) folder.refuse_input_inside(d, "the shard");
  const ExperimentOutputs outputs = experiment_outputs(m.parameters, m.params, m.rows);
  const double wall_s = seconds_since(wall_start);
  write_experiment_outputs(folder, outputs, {{"merge_s", wall_s}, {"shards", m.shards_wall_clock}});
  if (!o.quiet) print_summary(outputs, o.out_dir, wall_s, m.rows.size());
  return 0;
}

// The sweeps: each a comma list of values, every combination a condition.
void add_sweep_options(CLI::App* cmd, const std::shared_ptr<ExperimentOptions>& o, const char* loss_help) {
  const ExperimentParams& p = o->params;
  add_number_list_option(
      cmd, "--loss", [o](std::vector<double> v) { o->params.losses = std::move(v); }, loss_help, 0.0, 0.99, p.losses);
  add_number_list_option(
      cmd, "--move-time",
      [o](std::vector<double> v) {
        o->params.move_times_s = std::move(v);
        o->move_time_given = true;
      },
      "grid backend: seconds per move from cell centre to centre, one or a comma list (a sweep); default 1 "
      "(sensitivity: 1,2,5,10)",
      0.01, 3600.0, {});
  add_number_list_option(
      cmd, "--timeout", [o](std::vector<double> v) { o->params.timeouts_s = std::move(v); },
      "heartbeat timeouts (routing.timeout_s), one or a comma list (a sweep), each above the scenario's heartbeat_s "
      "(3 s); default: the scenario's (10 s, the prototype's; sensitivity: 4,10,20)",
      0.01, 3600.0, {});
  add_number_list_option(
      cmd, "--suspect-after", [o](std::vector<double> v) { o->params.suspect_after_s = std::move(v); },
      "routing.suspect_after_s, one or a comma list (a sweep): a cell routes around a neighbour silent this long, "
      "or that left a reservation unanswered, until it answers; 0: off, the paper's detection (default)",
      0.0, 3600.0, o->params.suspect_after_s);
  add_number_list_option(cmd, "--q", [o](std::vector<double> v) { o->params.qs = std::move(v); },
                         "recovery probabilities per second, a comma list (the paper's 0.05,0.01)", 0.0, 1.0, {});
}

// Which trials this process runs: a shard, one alone, or (hidden) a worker's.
void add_choice_options(CLI::App* cmd, const std::shared_ptr<ExperimentOptions>& o) {
  CLI::Option* shard = cmd->add_option("--shard", o->shard,
                                       "run only shard I of N (1-based): the trials with index % N == I - 1; "
                                       "`afada experiment merge` joins the shards");
  CLI::Option* only = cmd->add_option_function<std::size_t>(
      "--only", [o](std::size_t i) { o->choice.only = i; },
      "run only trial ROW (the index column of trials.csv), writing its row, metrics.json and moves.csv");
  CLI::Option* worker = cmd->add_option("--worker-trials", o->choice.worker_trials)->group("");  // hidden, for children
  shard->excludes(only);
  worker->excludes(only);
  worker->excludes(shard);
}

void add_trial_options(CLI::App* cmd, const std::shared_ptr<ExperimentOptions>& o, const char* loss_help) {
  ExperimentParams& p = o->params;
  cmd->add_option("--out", o->out_dir,
                  "folder for trials.csv, summary.json, summary.md and steps-FIELD.svg (created if missing)")
      ->required();
  cmd->add_option("--reps", p.reps, "repetitions per field, q, loss, move time and method")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}))
      ->capture_default_str();
  cmd->add_option("--jobs", o->jobs,
                  "trials at once: threads on the grid backend, child processes on SUMO (one simulation per "
                  "process); default: the hardware threads")
      ->check(CLI::Range(1U, 1024U));
  add_backend_option(cmd, p.backend, "world backend: grid (built in, fast) or sumo (libsumo)");
  add_sweep_options(cmd, o, loss_help);
  cmd->add_option("--fields", p.fields,
                  "fields, a comma list of scenarios/paper-FIELD.yaml names; `paper` stands for today's three "
                  "(simple-loop,two-bridge,two-loop, the default), `revisited` for simple-loop-revisited,"
                  "two-bridge-revisited,two-loop (docs/paper-fields.md)")
      ->delimiter(',');
  add_seed_option(
      cmd, "--seed", [o](std::uint64_t s) { o->params.master_seed = s; },
      "master seed: every trial's seed is derived from it, the field, q and rep (default 1)");
  cmd->add_option("--time-limit", p.time_limit_s, "scenario seconds a trial may take; not done by then = failed")
      ->check(finite_range(1.0, 1e7))
      ->capture_default_str();
  cmd->add_option_function<double>(
         "--random-choice", [o](double v) { o->params.random_choice = v; },
         "probability that a cell asks a random other neighbour after a refusal or an unanswered request "
         "(protocol.random_choice; default: the scenario's, 0.5)")
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--scenarios", p.scenario_dir, "folder of the paper-FIELD.yaml scenarios")
      ->check(CLI::ExistingDirectory)
      ->capture_default_str();
  add_memory_option(cmd, p.max_memory);
  add_choice_options(cmd, o);
  add_quiet_flag(cmd, o->quiet, "print nothing but errors (no progress line)");
}

}  // namespace

void add_experiment_command(CLI::App& app, int& exit_code) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's evaluation (§V): AFADA against self-nav");
  exp->require_subcommand(1);
  const char* loss_sweep = "message loss, cell channel and vehicle link alike; a comma list is a sweep";

  const auto [paper, paper_o] = add_command<ExperimentOptions>(
      *exp, "paper", "Round trips on the paper's fields with failing cells, AFADA against self-nav, Mann-Whitney U",
      exit_code, run_experiment);
  add_trial_options(paper, paper_o, loss_sweep);

  auto loss = std::make_shared<ExperimentOptions>();
  loss->params.command = "loss";
  loss->params.losses = {0.0, 0.05, 0.1, 0.2, 0.3};
  const auto l = add_command(*exp, "loss", "The paper's experiment over a message-loss sweep (default 0 to 0.3)",
                             exit_code, run_experiment, loss)
                     .first;
  add_trial_options(l, loss, "message losses of the sweep, cell channel and vehicle link alike");

  auto sens = std::make_shared<ExperimentOptions>();
  sens->params.command = "sensitivity";
  sens->params.move_times_s = {1.0, 2.0, 5.0, 10.0};
  sens->params.timeouts_s = {4.0, 10.0, 20.0};
  const auto s =
      add_command(
          *exp, "sensitivity",
          "The paper's experiment over move time x heartbeat timeout x q (default 1,2,5,10 s x 4,10,20 s x 0.05,0.01), "
          "with a heat map of AFADA's advantage per field (advantage-FIELD.svg)",
          exit_code, run_experiment, sens)
          .first;
  add_trial_options(s, sens, loss_sweep);

  const auto [m, merge] = add_command<MergeOptions>(
      *exp, "merge", "Join the shards of one experiment into the outputs of one whole run", exit_code, run_merge);
  add_merge_options(m, *merge, "folder for the merged outputs (created if missing)");
}

}  // namespace afada
