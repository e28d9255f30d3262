#include "app/capacity_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "app/progress.hpp"
#include "app/sumo_worlds.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "parking/capacity_runner.hpp"
#include "parking/capacity_table.hpp"

namespace afada {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using parking::CapacityParams;

struct CapacityOptions {
  CapacityParams params;
  std::string rates;
  std::vector<std::string> methods = {"afada", "native"};
  unsigned jobs = 1;
  std::string shard;
  std::string work_dir;  // default: <out>.work
  std::string out_dir;
  bool keep_work = false;
  bool quiet = false;
};

std::string duration_text(double s) {
  if (s < 0) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.0f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

// Writes the outputs into `folder` and puts it in place.
void write_outputs(OutputFolder& folder, const parking::CapacityOutputs& o, const ordered_json& wall) {
  const fs::path& dir = folder.path();
  OutputFiles out;
  for (const char* f : {"runs.csv", "capacity.json", "capacity.md", "wall_clock.json"}) out.reserve(dir / f, "--out");
  for (const auto& [name, svg] : o.plots) out.reserve(dir / name, "--out");
  out.add(dir / "runs.csv", o.runs_csv);
  out.add(dir / "capacity.json", o.capacity.dump(2) + "\n");
  out.add(dir / "capacity.md", o.capacity_md);
  out.add(dir / "wall_clock.json", wall.dump(2) + "\n");
  for (const auto& [name, svg] : o.plots) out.add(dir / name, svg);
  out.commit();
  folder.commit();
}

ordered_json runs_wall(const std::vector<parking::CapacityRow>& rows) {
  ordered_json runs = ordered_json::array();
  double sum = 0.0;
  for (const parking::CapacityRow& r : rows) {
    runs.push_back({{"index", r.spec.index}, {"wall_s", r.wall_s}});
    sum += r.wall_s;
  }
  return {{"sum_of_runs_s", sum}, {"runs", runs}};
}

void print_capacity(const parking::CapacityOutputs& o, const std::string& shown) {
  std::cout << "afada parking capacity\n";
  const std::string& md = o.capacity_md;
  const std::size_t from = md.find("## Capacity");
  const std::size_t to = md.find("\n\n", md.find("|---", from));
  if (from != std::string::npos) std::cout << md.substr(from + 13, to - from - 13) << "\n";
  std::cout << fmt::format(
      "wrote {}: runs.csv, capacity.json, capacity.md, entered.svg, served.svg, queue.svg, search.svg, "
      "wall_clock.json\n",
      shown);
}

// The study's parameters from the options' texts, checked (InputError naming the option).
void read_capacity_options(CapacityOptions& o) {
  CapacityParams& p = o.params;
  p.rates_per_h = parking::parse_rates(o.rates, "--rates");
  p.methods.clear();
  for (const std::string& m : o.methods) p.methods.push_back(parking::parse_capacity_method(m, "--methods"));
  if (!o.shard.empty()) p.shard = parse_shard(o.shard, "--shard");
  if (o.jobs < 1) throw InputError("--jobs", 0, "at least 1");
  parking::check_capacity_params(p);
}

// The progress line, and once a line on a resumed study.
std::function<void(const parking::StudyProgress&)> study_progress(const ProgressLine& line, bool quiet,
                                                                  const fs::path& work) {
  return [&line, quiet, work, resumed_shown = std::size_t{0}](const parking::StudyProgress& s) mutable {
    if (s.resumed > 0 && resumed_shown == 0 && !quiet) {
      std::cerr << fmt::format("afada parking capacity: resuming: {} of {} runs already done in {}\n", s.resumed,
                               s.total, work.string());
      resumed_shown = s.resumed;
    }
    line.note(fmt::format("runs {}/{} done, {} unbounded, {} failed, {} left", s.done, s.total, s.unbounded, s.errors,
                          duration_text(s.left_s)));
  };
}

int run_capacity(CapacityOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  read_capacity_options(o);
  const CapacityParams& p = o.params;
  const std::vector<parking::StudyLot> lots = parking::load_lots(p);
  const ordered_json parameters = parking::capacity_parameters(p, lots);
  std::vector<parking::CapacityRunSpec> mine;
  for (const parking::CapacityRunSpec& t : parking::plan_capacity_runs(p)) {
    if (in_shard(t.index, p.shard)) mine.push_back(t);
  }
  const fs::path work = o.work_dir.empty() ? fs::path(o.out_dir + ".work") : fs::path(o.work_dir);
  const ordered_json plan = parking::work_plan(parameters, p.shard);
  parking::check_work_folder(work, plan);
  // The outputs go into a scratch folder beside --out, put in its place when
  // complete (src/core/output_files.hpp); the work folder outlives an interrupt.
  OutputFolder folder(o.out_dir, "--out");
  for (const std::string& lot : p.lots) folder.refuse_input_inside(lot, "the lot");
  folder.refuse_input_inside(work, "the work folder (--work)");
  parking::open_work_folder(work, plan);

  parking::StudyRunner runner;
  runner.jobs = o.jobs;
  if (p.backend == "sumo") runner.make_world = capacity_world_maker(o.jobs <= 1);
  runner.worker_argv = [&work](std::size_t index) {
    return std::vector<std::string>{"afada", "parking", "capacity-worker", work.string(), std::to_string(index)};
  };
  {
    const ProgressLine line(o.quiet);
    runner.progress = study_progress(line, o.quiet, work);
    parking::run_study(p, lots, mine, work, runner);
  }
  const auto finished = parking::finished_runs(work, p);
  std::vector<parking::CapacityRow> rows;
  for (const parking::CapacityRunSpec& t : mine) rows.push_back(finished.at(t.index));
  const parking::CapacityOutputs outputs = parking::capacity_outputs(parameters, p, rows);
  ordered_json wall = runs_wall(rows);
  wall["total_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  wall["jobs"] = o.jobs;
  wall["note"] = "wall clock, not deterministic; a resumed study's total counts only its last process";
  write_outputs(folder, outputs, wall);
  if (!o.keep_work) fs::remove_all(work);
  if (!o.quiet) print_capacity(outputs, o.out_dir);
  return 0;
}

// A worker process: one run of the work folder's study.
int run_worker(const std::string& work, std::size_t index) {
  const ordered_json plan = parking::read_work_plan(work);
  CapacityParams p = parking::capacity_params_from_json(plan.at("parameters"), work + "/plan.json");
  const std::vector<parking::StudyLot> lots = parking::load_lots(p);
  if (parking::capacity_parameters(p, lots) != plan.at("parameters")) {
    throw InputError(work + "/plan.json", 0, "a lot's file changed since the study began");
  }
  const std::vector<parking::CapacityRunSpec> all = parking::plan_capacity_runs(p);
  if (index >= all.size()) throw InputError("capacity-worker", 0, fmt::format("no run {}", index));
  parking::CapacityWorldMaker maker;
  if (p.backend == "sumo") maker = capacity_world_maker(false);
  (void)parking::run_into_work(p, lots, all[index], work, maker);
  return 0;
}

int run_merge(const MergeOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<parking::CapacityShard> shards;
  for (const std::string& d : o.dirs) {
    if (fs::exists(o.out_dir) && fs::exists(d) && fs::equivalent(d, o.out_dir)) {
      throw InputError("--out", 0, fmt::format("{} is one of the shards it merges: write to another folder", d));
    }
    shards.push_back(parking::read_capacity_shard(d));
  }
  parking::MergedCapacity m = parking::merge_capacity_shards(shards);
  OutputFolder folder(o.out_dir, "--out");
  for (const std::string& d : o.dirs) folder.refuse_input_inside(d, "the shard");
  // Each shard's wall clock, as its own wall_clock.json says (if it is there).
  ordered_json shard_walls = ordered_json::array();
  for (const std::string& d : o.dirs) {
    const fs::path f = fs::path(d) / "wall_clock.json";
    ordered_json w = nullptr;
    if (fs::exists(f)) w = ordered_json::parse(read_input_file(f, "shard's wall clock"), nullptr, false);
    shard_walls.push_back({{"dir", d}, {"wall_clock", w}});
  }
  const parking::CapacityOutputs outputs = parking::capacity_outputs(m.parameters, m.params, m.rows);
  const ordered_json wall = {
      {"merge_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()},
      {"shards", shard_walls},
      {"note", "wall clock, not deterministic"}};
  write_outputs(folder, outputs, wall);
  if (!o.quiet) print_capacity(outputs, o.out_dir);
  return 0;
}

}  // namespace

void add_capacity_commands(CLI::App& parking, int& exit_code) {
  const auto [cmd, o] = add_command<CapacityOptions>(
      parking, "capacity",
      "A capacity study: served per hour, entry queue and time to find a bay against demand, over seeds, per lot "
      "and control method, and each method's capacity (docs/capacity.md)",
      exit_code, run_capacity);
  CapacityParams& p = o->params;
  cmd->add_option("LOT", p.lots, "the lots: afada maps with bays, entries and exits (several: one picture)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--rates", o->rates, "demand rates, vehicles per hour: FROM:TO:STEP (e.g. 100:600:100) or one")
      ->required();
  cmd->add_option("--seeds", p.seeds, "runs per lot, rate and method (seeds --seed, --seed + 1, ...)")
      ->capture_default_str();
  add_seed_option(
      cmd, "--seed", [o = o](std::uint64_t s) { o->params.first_seed = s; }, "seed of the first repetition")
      ->default_str("1");
  cmd->add_option("--methods", o->methods, "comma-separated: afada (single-step), afada-multi, native (SUMO's own)")
      ->delimiter(',')
      ->default_str("afada,native");
  cmd->add_option("--dwell", p.dwell, "dwell in a bay: fixed:S, exp:MEAN, uniform:MIN:MAX, lognormal:MEAN:SIGMA")
      ->capture_default_str();
  cmd->add_option("--hours", p.hours, "the demand window, hours")->capture_default_str();
  cmd->add_option("--drain", p.drain_s, "simulated after the window, s (every measure is of the window)")
      ->capture_default_str();
  add_backend_option(cmd, p.backend, "world of the afada runs: sumo (libsumo) or grid; native is SUMO");
  add_rule_option(cmd, p.rule,
                  "traffic rule of the afada runs: inherit (bay booking and priority inheritance, the default; "
                  "docs/reservation-protocol.md), priority or random");
  cmd->add_option("--jobs", o->jobs, "runs at once, each in a worker process of its own")->capture_default_str();
  cmd->add_option("--shard", o->shard,
                  "run only shard I of N (1-based): the runs with index % N == I - 1; `afada parking "
                  "capacity-merge` joins the shards");
  cmd->add_option("--work", o->work_dir,
                  "folder of the finished runs, kept until the outputs are complete: a study run again resumes "
                  "from it (default: OUT.work)");
  cmd->add_flag("--keep-work", o->keep_work, "keep the work folder after the outputs are written");
  cmd->add_option("--out", o->out_dir,
                  "folder: runs.csv, capacity.json, capacity.md, entered.svg, served.svg, queue.svg, search.svg, "
                  "wall_clock.json")
      ->required();
  add_quiet_flag(cmd, o->quiet);

  const auto [merge, m] = add_command<MergeOptions>(
      parking, "capacity-merge", "Join the shards of one capacity study into the outputs of one whole run (same bytes)",
      exit_code, run_merge);
  add_merge_options(merge, *m, "folder for the merged outputs");

  auto work = std::make_shared<std::string>();
  auto index = std::make_shared<std::size_t>(0);
  CLI::App* worker = parking.add_subcommand("capacity-worker", "One run of a capacity study's work folder (internal)");
  worker->group("");  // hidden: `parking capacity --jobs N` starts these
  worker->add_option("WORK", *work, "the work folder")->required();
  worker->add_option("INDEX", *index, "the run")->required();
  worker->callback([work, index, &exit_code] { exit_code = run_worker(*work, *index); });
}

}  // namespace afada
