#include "experiments/experiment_run.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <map>
#include <stdexcept>

#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "experiments/run_record.hpp"

namespace afada {

namespace {

namespace fs = std::filesystem;

template <typename T>
void check_unique(const std::vector<T>& v, const char* option) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) {
      if (v[i] == v[j]) throw InputError(option, 0, fmt::format("{} is given twice", v[i]));
    }
  }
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

struct Worker {
  std::optional<ChildProcess> process;
  int out = -1;  // its stdout: a line "done INDEX 0|1" per trial; -1 once it has closed
  fs::path dir;
  std::vector<std::size_t> trials;
  std::string pending;
};

Worker spawn_worker(const TrialRunner& runner, const fs::path& dir, std::vector<std::size_t> trials) {
  Worker w;
  w.dir = dir;
  w.trials = std::move(trials);
  fs::create_directories(dir);
  ChildSpec spec;
  spec.argv = runner.worker_argv(dir, w.trials);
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

// Reads what `w` printed; false once it has closed its stdout.
bool read_worker(Worker& w, const TrialRunner& runner) {
  char buf[512];
  const ssize_t got = ::read(w.out, buf, sizeof buf);
  if (got <= 0) {
    w.out = -1;  // closed with its ChildProcess
    return false;
  }
  w.pending.append(buf, static_cast<std::size_t>(got));
  for (auto nl = w.pending.find('\n'); nl != std::string::npos; nl = w.pending.find('\n')) {
    const std::string line = w.pending.substr(0, nl);
    w.pending.erase(0, nl + 1);
    if (line.rfind("done ", 0) == 0 && runner.on_done) {
      TrialResult r;
      r.done = line.back() == '1';
      runner.on_done(r);
    }
  }
  return true;
}

// Waits for every worker; std::runtime_error naming the first that failed.
void wait_for_workers(std::vector<Worker>& workers) {
  std::string failure;
  const std::size_t n = workers.size();
  for (std::size_t k = 0; k < n; ++k) {
    const int status = workers[k].process->wait();  // the exit code, or 128 + a signal
    if (failure.empty() && status != 0) {
      failure = fmt::format("worker process {} of {} failed ({}); see its message above", k + 1, n,
                            status > 128 ? std::string("killed") : fmt::format("exit {}", status));
    }
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

// The workers' rows in the order of `trials`.
std::vector<TrialResult> collect_rows(const std::vector<Worker>& workers, const std::vector<TrialSpec>& trials) {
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

// N child processes of this program each run every N-th of the trials, one after
// the other, into a scratch folder; their rows come back in the order of `trials`.
std::vector<TrialResult> run_in_workers(const std::vector<TrialSpec>& trials, const TrialRunner& runner,
                                        const fs::path& scratch) {
  const std::size_t n = std::min<std::size_t>(runner.jobs, trials.size());
  std::vector<std::vector<std::size_t>> parts(n);
  for (std::size_t i = 0; i < trials.size(); ++i) parts[i % n].push_back(trials[i].index);
  std::vector<Worker> workers;
  for (std::size_t k = 0; k < n; ++k) {
    workers.push_back(spawn_worker(runner, scratch / fmt::format("worker-{}", k), parts[k]));
  }
  std::size_t open = n;
  while (open > 0) {
    std::vector<pollfd> fds;
    for (const Worker& w : workers) fds.push_back({w.out, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR) break;
    for (std::size_t k = 0; k < n; ++k) {
      if (workers[k].out < 0 || (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      if (!read_worker(workers[k], runner)) --open;
    }
  }
  wait_for_workers(workers);
  return collect_rows(workers, trials);
}

}  // namespace

void check_experiment_params(ExperimentParams& p, bool move_time_given) {
  p.fields = expand_field_sets(p.fields);
  check_unique(p.fields, "--fields");
  check_unique(p.qs, "--q");
  check_unique(p.losses, "--loss");
  check_unique(p.move_times_s, "--move-time");
  check_unique(p.timeouts_s, "--timeout");
  check_unique(p.suspect_after_s, "--suspect-after");
  if (p.backend == "sumo") {
    if (move_time_given) {
      throw InputError("--move-time", 0,
                       "SUMO moves its vehicles itself (a car on cells of cell_size_m): --move-time is for --backend "
                       "grid");
    }
    p.move_times_s.clear();
  }
}

std::vector<TrialSpec> chosen_trials(const std::vector<TrialSpec>& plan, const TrialChoice& choice) {
  std::vector<TrialSpec> mine;
  if (choice.only) {
    if (*choice.only >= plan.size()) {
      throw InputError("--only", 0,
                       fmt::format("no trial {}: this experiment has trials 0 to {}", *choice.only, plan.size() - 1));
    }
    mine.push_back(plan[*choice.only]);
  } else if (!choice.worker_trials.empty()) {
    for (std::size_t i : parse_index_list(choice.worker_trials, plan.size())) mine.push_back(plan[i]);
  } else {
    for (const TrialSpec& t : plan) {
      if (in_shard(t.index, choice.shard)) mine.push_back(t);
    }
  }
  return mine;
}

std::string worker_done_line(const TrialResult& r) { return fmt::format("done {} {}", r.spec.index, r.done ? 1 : 0); }

TrialRows run_chosen_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                            const ExperimentParams& p, const TrialRunner& runner, const fs::path& scratch) {
  TrialRows out;
  if (p.backend == "sumo" && runner.jobs > 1 && trials.size() > 1) {
    out.processes = std::min<std::size_t>(runner.jobs, trials.size());
    out.rows = run_in_workers(trials, runner, scratch);
  } else {
    const unsigned threads = p.backend == "sumo" ? 1U : runner.jobs;
    out.rows = run_trials(fields, trials, p, threads, runner.make_world, runner.on_done);
  }
  return out;
}

TrialResult run_only_trial(const FieldScenario& field, const TrialSpec& t, const ExperimentParams& p,
                           const WorldMaker& make_world, OutputFolder& folder) {
  const auto wall_start = std::chrono::steady_clock::now();
  const fs::path& dir = folder.path();
  OutputFiles out;
  out.reserve(dir / "trials.csv", "--out");
  Scenario s = trial_scenario(field.scenario, t, p);
  reserve_run_record(out, dir, s, "--out");
  TrafficRun::WorldFactory factory;
  if (make_world) factory = make_world(s);
  TrafficRun run(std::move(s), factory);
  run.run();
  const TrialResult r = trial_result(run, t);
  TrafficReportInfo info;
  info.scenario_file = field.file.string();
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.add(dir / "trials.csv", trials_csv({r}, p.backend));
  add_run_record(out, dir, run, run_record(run, info));
  out.commit();
  folder.commit();
  return r;
}

void write_experiment_outputs(OutputFolder& folder, const ExperimentOutputs& outputs,
                              const nlohmann::ordered_json& wall) {
  const fs::path& dir = folder.path();
  OutputFiles out;
  out.reserve(dir / "trials.csv", "--out");
  out.reserve(dir / "summary.json", "--out");
  out.reserve(dir / "summary.md", "--out");
  for (const auto& [name, svg] : outputs.plots) out.reserve(dir / name, "--out");
  nlohmann::ordered_json summary = outputs.summary;
  summary["wall_clock"] = wall;
  out.add(dir / "trials.csv", outputs.trials_csv);
  out.add(dir / "summary.json", summary.dump(2) + "\n");
  out.add(dir / "summary.md", outputs.summary_md);
  for (const auto& [name, svg] : outputs.plots) out.add(dir / name, svg);
  out.commit();
  folder.commit();
}

void run_worker_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                       const ExperimentParams& p, const WorldMaker& make_world,
                       const std::function<void(const TrialResult&)>& on_done, OutputFolder& folder) {
  const fs::path& dir = folder.path();
  OutputFiles out;
  out.reserve(dir / "trials.csv", "--out");
  const std::vector<TrialResult> rows = run_trials(fields, trials, p, 1, make_world, on_done);
  out.add(dir / "trials.csv", trials_csv(rows, p.backend));
  out.commit();
  folder.commit();
}

}  // namespace afada
