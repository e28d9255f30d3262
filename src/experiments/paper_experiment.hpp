// The paper's evaluation (§V): one robot's round trips s -> g -> s on the
// paper's fields while the may-fail cells fail (p per second, when free) and recover
// (q), AFADA against the self-nav baseline (§V-B), a number of repetitions per
// condition, compared by the two-tailed Mann–Whitney U test over the finished trials
// (§V-C). Here: the plan of the trials (their order, their seeds, their shard,
// core/shard.hpp), running them (on threads for the grid backend), and their table
// and summary: trials.csv, summary.json, summary.md and one box plot per field
// (docs/paper-evaluation.md). The merge of shards is experiments/paper_merge.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/shard.hpp"
#include "experiments/step_attribution.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_run.hpp"

namespace afada {

struct ExperimentParams {
  std::string command = "paper";  // the subcommand: "paper" or "loss" (their defaults differ)
  std::vector<std::string> fields = {"simple-loop", "two-bridge", "two-loop"};
  std::filesystem::path scenario_dir = "scenarios";  // holds paper-<field>.yaml
  std::vector<double> qs = {0.05, 0.01};             // the paper's two recovery probabilities
  std::vector<double> losses = {0.0};                // per message, cell channel and vehicle link alike
  // Grid backend: seconds a move takes from one cell centre to the next (the shipped
  // scenarios' world.move_time_s). SUMO decides its own: empty there.
  std::vector<double> move_times_s = {1.0};
  // Heartbeat timeouts (routing.timeout_s) of a sweep; empty: the scenario's (the
  // prototype's 10 s).
  std::vector<double> timeouts_s;
  // routing.suspect_after_s of a sweep: 0 is the paper's detection (a neighbour is
  // dropped after the timeout), > 0 lets a cell route around a neighbour silent for
  // that long, or that left a reservation unanswered, at once (cells/suspicion.hpp).
  std::vector<double> suspect_after_s = {0.0};
  std::size_t reps = 30;  // the paper's 30 repetitions per condition and method
  std::uint64_t master_seed = 1;
  std::string backend = "grid";  // grid | sumo
  double time_limit_s = 3600.0;  // scenario seconds; a trial not done by then has failed
  // The cells' chance of asking a random other neighbour after a refusal or an
  // unanswered request (protocol.random_choice, the paper's deadlock breaker); none:
  // the scenario's (0.5 by default).
  std::optional<double> random_choice;
  Shard shard;
  // The most the routing's estimated memory may be on each field's map (--max-memory,
  // core/memory_size.hpp), checked when the fields are loaded, before any trial.
  MemoryLimit max_memory;
  nlohmann::ordered_json backend_details;  // what the backend says of itself (SUMO's vehicle), or null
};

// One trial: a field, a condition (q, loss, move time), a method and a repetition.
struct TrialSpec {
  std::size_t index = 0;  // 0-based position in the whole plan
  std::string field;
  double q = 0.0;
  double loss = 0.0;
  std::optional<double> move_time_s;  // grid only
  std::optional<double> timeout_s;    // none: the scenario's
  double suspect_after_s = 0.0;       // 0: off
  Controller method = Controller::Afada;
  std::size_t rep = 1;  // 1-based
  std::uint64_t seed = 0;
};

struct TrialResult {
  TrialSpec spec;
  bool done = false;           // every destination reached within the time limit
  std::uint64_t steps = 0;     // moves from cell to cell (VehicleOutcome::steps), the paper's score
  double sim_time_s = 0.0;     // scenario seconds to the last destination, or to where the run stopped
  double warmup_s = 0.0;       // routing alone before the robot started
  std::size_t failures = 0;    // cell failures the failure process drew
  std::size_t violations = 0;  // collisions and illegal moves the safety monitor saw (never expected)
  StepAttribution attribution; // why the robot took the steps above the optimum (from its trace)
};

// The seed of repetition `rep` of `field` at recovery probability `q`, shared by both
// methods (and every loss and move time) so that they face the same failure process:
// derive_seed(master, Scenario, FNV-1a 64 of "<field>/<q>/<rep>"), q written as the
// shortest decimal that reads back exactly, kept below 2^48 (exact in spreadsheets).
std::uint64_t trial_seed(std::uint64_t master, std::string_view field, double q, std::size_t rep);

// Every trial in index order: field, q, loss, move time, timeout, suspicion, method
// (afada, self_nav), rep; the shard is not applied.
std::vector<TrialSpec> plan_trials(const ExperimentParams& p);

// The named sets of fields in a --fields list, expanded in place: "paper" (today's
// simple-loop, two-bridge, two-loop) and "revisited" (simple-loop-revisited,
// two-bridge-revisited, two-loop: docs/paper-fields.md); other names stay.
std::vector<std::string> expand_field_sets(const std::vector<std::string>& names);

struct FieldScenario {
  std::string name;
  std::filesystem::path file;  // as the command line named it (scenario_dir / paper-<name>.yaml)
  std::string fingerprint;     // FNV-1a 64 of the file's bytes, hex: shards must have used the same file
  Scenario scenario;
};

// Reads paper-<field>.yaml for every field. InputError for an unknown field (naming
// the fields the folder has) or a scenario without `dynamics`.
std::vector<FieldScenario> load_fields(const ExperimentParams& p);

// The field's scenario made into the trial's: its seed, controller, q, both losses,
// move time and time limit (finalized).
Scenario trial_scenario(const Scenario& field, const TrialSpec& t, const ExperimentParams& p);

// Gives the world of a trial's run (none: the grid), and may adjust the scenario for
// it (the SUMO backend sets the protocol timing to SUMO's longest move).
using WorldMaker = std::function<TrafficRun::WorldFactory(Scenario&)>;

TrialResult run_trial(const Scenario& field, const TrialSpec& t, const ExperimentParams& p,
                      const WorldMaker& make_world = {});
// The result of a trial that has run (also used for a reproduced one).
TrialResult trial_result(const TrafficRun& run, const TrialSpec& t);

// Runs `trials` on `jobs` threads, each trial a TrafficRun of its own (no shared
// mutable state); results in the order of `trials`, whatever `jobs`. `on_done` is
// called after each trial, one call at a time.
std::vector<TrialResult> run_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                                    const ExperimentParams& p, unsigned jobs, const WorldMaker& make_world,
                                    const std::function<void(const TrialResult&)>& on_done);

// trials.csv: header index,field,q,method,rep,seed,backend,loss,move_time_s,timeout_s,
// suspect_after_s,done,steps,sim_time_s,warmup_s,failures,violations,optimal,lost_detour,
// lost_approach,lost_new_failure,lost_stale,lost_disconnected,lost_other,wait_s,
// wait_disconnected_s; one row per trial in index order; numbers
// as the shortest decimals that read back exactly, so that reading and writing again
// gives the same bytes.
std::string trials_csv(const std::vector<TrialResult>& rows, const std::string& backend);
std::vector<TrialResult> parse_trials_csv(const std::string& text, const std::string& source);

// summary.json's "parameters": every effective value, the fields' scenarios and the
// master seed; `make_world` adjusts a field's timing as the trials' will.
nlohmann::ordered_json parameters_json(const ExperimentParams& p, const std::vector<FieldScenario>& fields,
                                       const WorldMaker& make_world = {});
// The plan-defining part back from summary.json (for merge); InputError naming `source`.
ExperimentParams params_from_json(const nlohmann::ordered_json& parameters, const std::string& source);

struct ExperimentOutputs {
  std::string trials_csv;
  nlohmann::ordered_json summary;  // without "wall_clock", which the caller adds
  std::string summary_md;
  std::vector<std::pair<std::string, std::string>> plots;  // file name (steps-<field>.svg), SVG
};

// Everything but the wall clock, from the rows of `p`'s shard (all of them when
// whole): the paper's table per field and condition, and the box plots.
ExperimentOutputs experiment_outputs(const nlohmann::ordered_json& parameters, const ExperimentParams& p,
                                     const std::vector<TrialResult>& rows);

}  // namespace afada
