#include "app/experiment_command.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include "app/cli_checks.hpp"
#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "experiments/paper_experiment.hpp"
#include "experiments/paper_merge.hpp"
#include "sim/traffic_report.hpp"
#include "sumo/sumo_backend.hpp"

namespace afada {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

unsigned hardware_jobs() { return std::max(1U, std::thread::hardware_concurrency()); }

struct ExperimentOptions {
  ExperimentParams params;
  std::string out_dir;
  unsigned jobs = hardware_jobs();
  std::string shard;
  std::optional<std::size_t> only;
  std::string worker_trials;  // hidden: a child process's trials (SUMO with --jobs > 1)
  bool move_time_given = false;
  bool quiet = false;
};

// "trials 37/360 done, 1 failed" on stderr, only on a terminal and without -q.
class TrialProgress {
 public:
  TrialProgress(bool quiet, std::size_t total) : show_(!quiet && isatty(STDERR_FILENO) != 0), total_(total) {}
  ~TrialProgress() {
    if (show_) std::fprintf(stderr, "\r%60s\r", "");
  }
  TrialProgress(const TrialProgress&) = delete;
  TrialProgress& operator=(const TrialProgress&) = delete;
  void trial_done(bool done) {
    ++finished_;
    failed_ += done ? 0 : 1;
    if (show_) std::fprintf(stderr, "\r  trials %zu/%zu done, %zu failed ", finished_, total_, failed_);
  }

 private:
  bool show_;
  std::size_t total_;
  std::size_t finished_ = 0;
  std::size_t failed_ = 0;
};

template <typename T>
void check_unique(const std::vector<T>& v, const char* option) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) {
      if (v[i] == v[j]) throw InputError(option, 0, fmt::format("{} is given twice", v[i]));
    }
  }
}

// Each trial writes its SUMO network into `dir` (one SUMO run at a time per process).
// A worker process, one of --jobs of them, uses one thread: the cores are taken.
WorldMaker sumo_world_maker(const fs::path& dir, bool two_threads) {
  return [dir, two_threads](Scenario& s) {
    auto backend = std::make_shared<sumo::SumoBackend>();
    backend->params.two_threads = two_threads;
    return sumo::prepare_sumo(s, dir, false, backend);
  };
}

ordered_json sumo_details() {
  const sumo::SumoWorldParams d;
  return {{"client", "libsumo"},
          {"step_s", d.step_s},
          {"vehicle_length_m", "min(3.2, 0.4 x cell_size_m)"},
          {"max_speed_mps", d.max_speed_mps},
          {"accel", d.accel},
          {"decel", d.decel}};
}

std::string join(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + fmt::format("{}", x);
  return s;
}

// The command line of a child process running `trials` of the same experiment.
std::vector<std::string> worker_args(const ExperimentOptions& o, const fs::path& dir,
                                     const std::vector<std::size_t>& trials) {
  const ExperimentParams& p = o.params;
  std::string fields;
  for (const std::string& f : p.fields) fields += (fields.empty() ? "" : ",") + f;
  std::string list;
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
                                fields,
                                "--q",
                                join(p.qs),
                                "--loss",
                                join(p.losses),
                                "--jobs",
                                "1",
                                "-q",
                                "--worker-trials",
                                list};
  if (!p.move_times_s.empty()) {
    a.emplace_back("--move-time");
    a.push_back(join(p.move_times_s));
  }
  if (!p.timeouts_s.empty()) {
    a.emplace_back("--timeout");
    a.push_back(join(p.timeouts_s));
  }
  a.emplace_back("--suspect-after");
  a.push_back(join(p.suspect_after_s));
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

struct Worker {
  std::optional<ChildProcess> process;
  int out = -1;  // its stdout: a line "done INDEX 0|1" per trial; -1 once it has closed
  fs::path dir;
  std::vector<std::size_t> trials;
  std::string pending;
};

Worker spawn_worker(const ExperimentOptions& o, const fs::path& dir, std::vector<std::size_t> trials) {
  Worker w;
  w.dir = dir;
  w.trials = std::move(trials);
  fs::create_directories(dir);
  ChildSpec spec;
  spec.argv = worker_args(o, dir, w.trials);
  spec.program = "/proc/self/exe";
  spec.out = ChildOutput::Capture;
  try {
    w.process.emplace(spec);
  } catch (const ChildError& e) {
    throw std::runtime_error(fmt::format("cannot start a worker process: {}", e.what()));
  }
  w.out = w.process->stdout_fd();
  return w;
}

// SUMO with --jobs N > 1: libsumo runs one simulation per process, so N child
// processes of this program each run every N-th of the trials, one after the other,
// into a scratch folder; their rows come back in the order of `trials`.
std::vector<TrialResult> run_in_workers(const ExperimentOptions& o, const std::vector<TrialSpec>& trials,
                                        const fs::path& scratch, TrialProgress& progress) {
  const std::size_t n = std::min<std::size_t>(o.jobs, trials.size());
  std::vector<std::vector<std::size_t>> parts(n);
  for (std::size_t i = 0; i < trials.size(); ++i) parts[i % n].push_back(trials[i].index);
  std::vector<Worker> workers;
  for (std::size_t k = 0; k < n; ++k)
    workers.push_back(spawn_worker(o, scratch / fmt::format("worker-{}", k), parts[k]));
  std::size_t open = n;
  while (open > 0) {
    std::vector<pollfd> fds;
    for (const Worker& w : workers) fds.push_back({w.out, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR) break;
    for (std::size_t k = 0; k < n; ++k) {
      if (workers[k].out < 0 || (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      char buf[512];
      const ssize_t got = ::read(workers[k].out, buf, sizeof buf);
      if (got <= 0) {
        workers[k].out = -1;  // closed with its ChildProcess
        --open;
        continue;
      }
      workers[k].pending.append(buf, static_cast<std::size_t>(got));
      for (auto nl = workers[k].pending.find('\n'); nl != std::string::npos; nl = workers[k].pending.find('\n')) {
        const std::string line = workers[k].pending.substr(0, nl);
        workers[k].pending.erase(0, nl + 1);
        if (line.rfind("done ", 0) == 0) progress.trial_done(line.back() == '1');
      }
    }
  }
  std::string failure;
  for (std::size_t k = 0; k < n; ++k) {
    const int status = workers[k].process->wait();  // the exit code, or 128 + a signal
    if (failure.empty() && status != 0) {
      failure = fmt::format("worker process {} of {} failed ({}); see its message above", k + 1, n,
                            status > 128 ? std::string("killed") : fmt::format("exit {}", status));
    }
  }
  if (!failure.empty()) throw std::runtime_error(failure);
  std::map<std::size_t, TrialResult> by_index;
  for (const Worker& w : workers) {
    const fs::path csv = w.dir / "trials.csv";
    for (TrialResult& r : parse_trials_csv(read_input_file(csv, "worker's trials"), csv.string())) {
      by_index.emplace(r.spec.index, std::move(r));
    }
  }
  std::vector<TrialResult> rows;
  for (const TrialSpec& t : trials) {
    const auto it = by_index.find(t.index);
    if (it == by_index.end()) throw std::runtime_error(fmt::format("a worker process lost trial {}", t.index));
    rows.push_back(it->second);
  }
  return rows;
}

std::vector<std::size_t> parse_index_list(const std::string& text, std::size_t plan_size) {
  std::vector<std::size_t> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    std::size_t v = 0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || v >= plan_size) {
      throw InputError("--worker-trials", 0, fmt::format("'{}' is not a trial index below {}", item, plan_size));
    }
    out.push_back(v);
    start = comma + 1;
  }
  return out;
}

// --only ROW: that trial alone, with the full record of `afada run` besides its row.
int run_only(const ExperimentOptions& o, OutputFolder& folder, const FieldScenario& field, const TrialSpec& t,
             const WorldMaker& maker) {
  const auto wall_start = std::chrono::steady_clock::now();
  const fs::path& dir = folder.path();
  OutputFiles out;
  for (const char* f : {"trials.csv", "metrics.json", "moves.csv"}) out.reserve(dir / f, "--out");
  Scenario s = trial_scenario(field.scenario, t, o.params);
  TrafficRun::WorldFactory factory;
  if (maker) factory = maker(s);
  TrafficRun run(std::move(s), factory);
  run.run();
  const TrialResult r = trial_result(run, t);
  TrafficReportInfo info;
  info.scenario_file = field.file.string();
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.add(dir / "trials.csv", trials_csv({r}, o.params.backend));
  out.add(dir / "metrics.json", traffic_metrics(run, info).dump(2) + "\n");
  out.add(dir / "moves.csv", moves_csv(run));
  out.commit();
  folder.commit();
  if (!o.quiet) {
    std::cout << fmt::format("afada experiment {} --only {}: {}, q {}, loss {}, {}, rep {}, seed {}\n",
                             o.params.command, t.index, t.field, t.q, t.loss, controller_name(t.method), t.rep, t.seed);
    std::cout << fmt::format("  {}, {} steps, {} s simulated after a warm-up of {} s, {} cell failures\n",
                             r.done ? "done" : "NOT done (failed)", r.steps, r.sim_time_s, r.warmup_s, r.failures);
    std::cout << fmt::format("  wrote {}, metrics.json and moves.csv\n", (folder.target() / "trials.csv").string());
  }
  return 0;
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

// Writes the outputs into `folder` and puts it in place.
void write_outputs(OutputFolder& folder, const ExperimentOutputs& outputs, const ordered_json& wall) {
  const fs::path& dir = folder.path();
  OutputFiles out;
  out.reserve(dir / "trials.csv", "--out");
  out.reserve(dir / "summary.json", "--out");
  out.reserve(dir / "summary.md", "--out");
  for (const auto& [name, svg] : outputs.plots) out.reserve(dir / name, "--out");
  ordered_json summary = outputs.summary;
  summary["wall_clock"] = wall;
  out.add(dir / "trials.csv", outputs.trials_csv);
  out.add(dir / "summary.json", summary.dump(2) + "\n");
  out.add(dir / "summary.md", outputs.summary_md);
  for (const auto& [name, svg] : outputs.plots) out.add(dir / name, svg);
  out.commit();
  folder.commit();
}

int run_experiment(ExperimentOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  ExperimentParams& p = o.params;
  p.fields = expand_field_sets(p.fields);
  check_unique(p.fields, "--fields");
  check_unique(p.qs, "--q");
  check_unique(p.losses, "--loss");
  check_unique(p.move_times_s, "--move-time");
  check_unique(p.timeouts_s, "--timeout");
  check_unique(p.suspect_after_s, "--suspect-after");
  if (!o.shard.empty()) p.shard = parse_shard(o.shard, "--shard");
  if (p.backend == "sumo") {
    if (o.move_time_given) {
      throw InputError("--move-time", 0,
                       "SUMO moves its vehicles itself (a car on cells of cell_size_m): --move-time is for --backend "
                       "grid");
    }
    p.move_times_s.clear();
    p.backend_details = sumo_details();
  }
  const std::vector<FieldScenario> fields = load_fields(p);
  const std::vector<TrialSpec> plan = plan_trials(p);
  std::vector<TrialSpec> mine;
  if (o.only) {
    if (*o.only >= plan.size()) {
      throw InputError("--only", 0,
                       fmt::format("no trial {}: this experiment has trials 0 to {}", *o.only, plan.size() - 1));
    }
    mine.push_back(plan[*o.only]);
  } else if (!o.worker_trials.empty()) {
    for (std::size_t i : parse_index_list(o.worker_trials, plan.size())) mine.push_back(plan[i]);
  } else {
    for (const TrialSpec& t : plan) {
      if (in_shard(t.index, p.shard)) mine.push_back(t);
    }
  }
  // The outputs go into a scratch folder beside --out, put in its place when
  // complete (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  const fs::path& dir = folder.path();
  std::optional<ScratchDir> scratch;
  WorldMaker maker;
  if (p.backend == "sumo") {
    scratch.emplace(fs::temp_directory_path(), "afada-experiment-");
    maker = sumo_world_maker(scratch->path(), o.worker_trials.empty());
  }
  if (o.only) {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.name == mine[0].field; });
    return run_only(o, folder, *it, mine[0], maker);
  }
  if (!o.worker_trials.empty()) {  // a child: rows only, and a line per trial for the parent's progress
    OutputFiles out;
    out.reserve(dir / "trials.csv", "--out");
    const auto rows = run_trials(fields, mine, p, 1, maker, [](const TrialResult& r) {
      std::cout << "done " << r.spec.index << ' ' << (r.done ? 1 : 0) << std::endl;
    });
    out.add(dir / "trials.csv", trials_csv(rows, p.backend));
    out.commit();
    folder.commit();
    return 0;
  }
  const ordered_json parameters = parameters_json(p, fields, maker);
  std::vector<TrialResult> rows;
  std::size_t processes = 1;
  {
    TrialProgress progress(o.quiet, mine.size());
    if (p.backend == "sumo" && o.jobs > 1 && mine.size() > 1) {
      processes = std::min<std::size_t>(o.jobs, mine.size());
      rows = run_in_workers(o, mine, scratch->path(), progress);
    } else {
      const unsigned threads = p.backend == "sumo" ? 1U : o.jobs;
      rows = run_trials(fields, mine, p, threads, maker,
                        [&progress](const TrialResult& r) { progress.trial_done(r.done); });
    }
  }
  const ExperimentOutputs outputs = experiment_outputs(parameters, p, rows);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  write_outputs(folder, outputs,
                {{"total_s", wall_s},
                 {"jobs", o.jobs},
                 {"processes", processes},
                 {"trials_per_s", static_cast<double>(rows.size()) / wall_s}});
  if (!o.quiet) print_summary(outputs, o.out_dir, wall_s, rows.size());
  return 0;
}

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool quiet = false;
};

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
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  write_outputs(folder, outputs, {{"merge_s", wall_s}, {"shards", m.shards_wall_clock}});
  if (!o.quiet) print_summary(outputs, o.out_dir, wall_s, m.rows.size());
  return 0;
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
  cmd->add_option("--backend", p.backend, "world backend: grid (built in, fast) or sumo (libsumo)")
      ->check(CLI::IsMember({"grid", "sumo"}))
      ->capture_default_str();
  add_number_list_option(
      cmd, "--loss", [o](std::vector<double> v) { o->params.losses = std::move(v); }, loss_help, 0.0, 0.99, p.losses);
  add_number_list_option(
      cmd, "--move-time",
      [o](std::vector<double> v) {
        o->params.move_times_s = std::move(v);
        o->move_time_given = true;
      },
      "grid backend: seconds per move from cell centre to centre, one or a comma list (a sweep); default 1 "
      "(sensitivity: 1,2,5,10)", 0.01,
      3600.0, {});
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
  cmd->add_option("--fields", p.fields, "fields, a comma list of scenarios/paper-FIELD.yaml names; `paper` stands for today's three "
                  "(simple-loop,two-bridge,two-loop, the default), `revisited` for simple-loop-revisited,"
                  "two-bridge-revisited,two-loop (docs/paper-fields.md)")->delimiter(',');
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
  CLI::Option* shard = cmd->add_option("--shard", o->shard,
                                       "run only shard I of N (1-based): the trials with index % N == I - 1; "
                                       "`afada experiment merge` joins the shards");
  CLI::Option* only = cmd->add_option_function<std::size_t>(
      "--only", [o](std::size_t i) { o->only = i; },
      "run only trial ROW (the index column of trials.csv), writing its row, metrics.json and moves.csv");
  CLI::Option* worker = cmd->add_option("--worker-trials", o->worker_trials)->group("");  // hidden, for children
  shard->excludes(only);
  worker->excludes(only);
  worker->excludes(shard);
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors (no progress line)");
}

}  // namespace

void add_experiment_command(CLI::App& app, int& exit_code) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's evaluation (§V): AFADA against self-nav");
  exp->require_subcommand(1);

  auto paper = std::make_shared<ExperimentOptions>();
  CLI::App* p = exp->add_subcommand(
      "paper", "Round trips on the paper's fields with failing cells, AFADA against self-nav, Mann-Whitney U");
  add_trial_options(p, paper, "message loss, cell channel and vehicle link alike; a comma list is a sweep");
  p->callback([paper, &exit_code] { exit_code = run_experiment(*paper); });

  auto loss = std::make_shared<ExperimentOptions>();
  loss->params.command = "loss";
  loss->params.losses = {0.0, 0.05, 0.1, 0.2, 0.3};
  CLI::App* l = exp->add_subcommand("loss", "The paper's experiment over a message-loss sweep (default 0 to 0.3)");
  add_trial_options(l, loss, "message losses of the sweep, cell channel and vehicle link alike");
  l->callback([loss, &exit_code] { exit_code = run_experiment(*loss); });

  auto sens = std::make_shared<ExperimentOptions>();
  sens->params.command = "sensitivity";
  sens->params.move_times_s = {1.0, 2.0, 5.0, 10.0};
  sens->params.timeouts_s = {4.0, 10.0, 20.0};
  CLI::App* s = exp->add_subcommand(
      "sensitivity",
      "The paper's experiment over move time x heartbeat timeout x q (default 1,2,5,10 s x 4,10,20 s x 0.05,0.01), "
      "with a heat map of AFADA's advantage per field (advantage-FIELD.svg)");
  add_trial_options(s, sens, "message loss, cell channel and vehicle link alike; a comma list is a sweep");
  s->callback([sens, &exit_code] { exit_code = run_experiment(*sens); });

  auto merge = std::make_shared<MergeOptions>();
  CLI::App* m = exp->add_subcommand("merge", "Join the shards of one experiment into the outputs of one whole run");
  m->add_option("DIR", merge->dirs, "the shards' --out folders, all of them")
      ->required()
      ->check(CLI::ExistingDirectory);
  m->add_option("--out", merge->out_dir, "folder for the merged outputs (created if missing)")->required();
  m->add_flag("-q,--quiet", merge->quiet, "print nothing but errors");
  m->callback([merge, &exit_code] { exit_code = run_merge(*merge); });
}

}  // namespace afada
