// Running the paper's experiment (experiments/paper_experiment.hpp) as `afada
// experiment` does: the options checked against each other, the trials this
// process runs (a shard, one trial alone, or a worker's list), run on threads for
// the grid or on worker processes of afada for SUMO (libsumo runs one simulation
// per process), and the outputs written all or nothing (core/output_files.hpp).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/output_files.hpp"
#include "experiments/paper_experiment.hpp"

namespace afada {

// Expands the field sets and refuses a value given twice in a sweep (InputError
// naming its option), and --move-time on SUMO, which moves its vehicles itself
// (the move-time sweep is then cleared). `move_time_given`: --move-time was given.
void check_experiment_params(ExperimentParams& p, bool move_time_given);

// Which trials of `plan` this process runs.
struct TrialChoice {
  std::optional<std::size_t> only;  // that trial alone (--only)
  std::string worker_trials;        // a worker process's: indices separated by commas
  Shard shard;
};
// InputError naming the option for a trial the plan does not have.
std::vector<TrialSpec> chosen_trials(const std::vector<TrialSpec>& plan, const TrialChoice& choice);

// How the trials are spread: threads on the grid, worker processes on SUMO.
struct TrialRunner {
  unsigned jobs = 1;
  WorldMaker make_world;  // none: the grid
  // The command line of a worker process running `trials` into `dir` (argv[0]
  // first; started as /proc/self/exe). It prints worker_done_line after each.
  std::function<std::vector<std::string>(const std::filesystem::path& dir, const std::vector<std::size_t>& trials)>
      worker_argv;
  std::function<void(const TrialResult&)> on_done;  // after each trial (a worker's: only `done`)
};
// The line a worker process prints after each of its trials.
std::string worker_done_line(const TrialResult& r);

struct TrialRows {
  std::vector<TrialResult> rows;  // in the order of the trials
  std::size_t processes = 1;      // worker processes used (1: this one)
};
// On SUMO with jobs > 1, worker processes in `scratch` (each every N-th trial);
// else threads (one on SUMO).
TrialRows run_chosen_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                            const ExperimentParams& p, const TrialRunner& runner, const std::filesystem::path& scratch);

// One trial alone with the full record of `afada run` beside its row, into
// `folder`: trials.csv, metrics.json and moves.csv.
TrialResult run_only_trial(const FieldScenario& field, const TrialSpec& t, const ExperimentParams& p,
                           const WorldMaker& make_world, OutputFolder& folder);

// Writes trials.csv, summary.json (with `wall` as its "wall_clock"), summary.md and
// the plots into `folder` and puts it in place.
void write_experiment_outputs(OutputFolder& folder, const ExperimentOutputs& outputs,
                              const nlohmann::ordered_json& wall);

// What a worker process does: `trials` one after the other on one thread, then
// their rows alone into `folder` (trials.csv); `on_done` after each.
void run_worker_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                       const ExperimentParams& p, const WorldMaker& make_world,
                       const std::function<void(const TrialResult&)>& on_done, OutputFolder& folder);

}  // namespace afada
