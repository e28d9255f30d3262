#include "app/parking_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/capacity_command.hpp"
#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "app/progress.hpp"
#include "app/sumo_worlds.hpp"
#include "core/child_process.hpp"
#include "core/output_files.hpp"
#include "parking/compare_study.hpp"
#include "parking/lot_demand.hpp"
#include "parking/lot_generator.hpp"
#include "parking/sumo_native.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada {

namespace {

struct GenerateOptions {
  int bays = 0;
  int aisles = 0;
  int bays_per_side = 0;
  int block = parking::LotDef{}.block;
  std::string layout = parking::to_string(parking::LotDef{}.layout);
  std::string access = parking::to_string(parking::LotDef{}.access);
  parking::LotRequest request;  // entries, exits, road bays; the size options and --block are set only if given
  std::string out_file;
  std::string sumo_dir;
  double cell_size_m = sumo::NetworkOptions{}.cell_size_m;
  bool quiet = false;
  // Which of the size options the user gave.
  CLI::Option* bays_opt = nullptr;
  CLI::Option* aisles_opt = nullptr;
  CLI::Option* per_side_opt = nullptr;
  CLI::Option* block_opt = nullptr;
};

int run_generate(GenerateOptions o) {
  if (o.bays_opt->count() > 0) o.request.bays = o.bays;
  if (o.aisles_opt->count() > 0) o.request.aisles = o.aisles;
  if (o.per_side_opt->count() > 0) o.request.bays_per_side = o.bays_per_side;
  if (o.block_opt->count() > 0) o.request.block = o.block;
  o.request.layout = parking::parse_lot_layout(o.layout);
  o.request.access = parking::parse_lot_access(o.access);
  const parking::LotDef def = parking::choose_layout(o.request);
  OutputFiles out;
  out.reserve(o.out_file, "--out");
  const std::string text = parking::lot_map_text(def);
  const GridMap map = GridMap::parse(text, o.out_file);
  const parking::LotSize size = parking::lot_size(def);
  // The network first: if netconvert fails, no map is written either.
  std::string sumo_note;
  if (!o.sumo_dir.empty()) {
    create_output_folder(o.sumo_dir, "--sumo");
    sumo::NetworkOptions options;
    options.cell_size_m = o.cell_size_m;
    const std::string stem = std::filesystem::path(o.out_file).stem().string();
    const sumo::NetworkFiles f = sumo::write_network(map, options, o.sumo_dir, stem);
    sumo_note = fmt::format("\n  wrote {}, {}, {} ({} m cells)", f.nodes.string(), f.edges.string(), f.net.string(),
                            o.cell_size_m);
  }
  out.add(o.out_file, text);
  out.commit();
  if (!o.quiet) {
    std::cout << fmt::format(
        "afada parking generate: {}\n  {}x{} grid, {} cells, {} bays\n  wrote {}{}\n"
        "  (rebuild: afada parking generate {} --out FILE)\n",
        parking::lot_summary(def), size.width, size.height, size.cells, size.bays, o.out_file, sumo_note,
        parking::lot_options(def));
  }
  return 0;
}

void add_generate_command(CLI::App& parking, int& exit_code) {
  const auto [cmd, o] = add_command<GenerateOptions>(
      parking, "generate",
      "Write a parking lot as an afada map: rows of bays on both sides of aisles, in one of four layouts "
      "(parking/README.md)",
      exit_code, run_generate);
  cmd->add_option("--layout", o->layout,
                  "one-way: one-way aisles (up, down, ...) between cross-aisles flowing east at the top and west at "
                  "the bottom, entries and exits on the bottom edge; two-way: the same with every aisle and "
                  "cross-aisle cell two-way; mixed: two-way aisles between the one-way cross-aisles; comb: two-way "
                  "dead-end aisles off a two-way road along the bottom, entry at its west end, exit at its east end")
      ->capture_default_str();
  cmd->add_option("--access", o->access,
                  "separate: entries and exits; single: one two-way cell that is entry and exit (not one-way)")
      ->capture_default_str();
  o->bays_opt = cmd->add_option("--bays", o->bays, "at least this many bays; picks the free sizes below");
  o->aisles_opt = cmd->add_option("--aisles", o->aisles, "aisles (one-way: an even number >= 2)");
  o->per_side_opt = cmd->add_option("--bays-per-side", o->bays_per_side, "bays along each side of every aisle");
  o->block_opt =
      cmd->add_option("--block", o->block, "at most this many bays in a row between two cross-aisles (not comb)")
          ->capture_default_str();
  cmd->add_option("--entries", o->request.entries,
                  "entries, below the 1st, 3rd, ... aisle: 1 .. aisles/2 rounded up (comb, single access: 1)")
      ->capture_default_str();
  cmd->add_option("--exits", o->request.exits,
                  "exits, below the 2nd, 4th, ... aisle: 1 .. aisles/2 (comb, single access: 1)")
      ->capture_default_str();
  cmd->add_flag("--road-bays", o->request.road_bays, "comb: also bays along the far side of the road");
  cmd->add_option("--out", o->out_file, "the afada map file to write")->required();
  cmd->add_option("--sumo", o->sumo_dir, "also write the SUMO network (as `afada net`) into this folder");
  cmd->add_option("--cell-size", o->cell_size_m, "with --sumo: side of a cell in metres")
      ->check(finite_range(0.05, 1000.0))
      ->capture_default_str();
  add_quiet_flag(cmd, o->quiet);
}

// ---- demand: shared by `demand`, `native` and `compare` ---------------------------

struct DemandOptions {
  parking::DemandRequest request;
  CLI::Option* rate_opt = nullptr;
  // The request, with whether --rate was given.
  parking::DemandRequest given() const {
    parking::DemandRequest r = request;
    r.rate_given = rate_opt->count() > 0;
    return r;
  }
};

void add_demand_options(CLI::App* cmd, DemandOptions& o) {
  parking::DemandRequest& r = o.request;
  cmd->add_option("LOT", r.lot_file, "the lot: an afada map with bays, entries and exits")
      ->required()
      ->check(CLI::ExistingFile);
  o.rate_opt = cmd->add_option("--rate", r.rate_per_h, "Poisson arrivals per hour over the whole lot");
  auto* hours = cmd->add_option("--hours", r.hours, "arrivals during this many hours")->capture_default_str();
  cmd->add_option("--dwell", r.dwell,
                  "dwell in a bay, s: fixed:S, exp:MEAN, uniform:MIN:MAX or lognormal:MEAN:SIGMA (also for route-file "
                  "vehicles without a stop duration)")
      ->capture_default_str();
  add_seed_option(
      cmd, "--seed", [&r](std::uint64_t s) { r.seed = s; }, "master seed of every random choice")
      ->default_str("1");
  cmd->add_option("--routes", r.routes_file, "arrivals from a SUMO route file (<vehicle>, <trip>, <flow>) instead")
      ->check(CLI::ExistingFile)
      ->excludes(o.rate_opt)
      ->excludes(hours);
  cmd->add_option("--entry-choice", r.entry_choice, "entry of a vehicle that names none: uniform or round-robin")
      ->capture_default_str();
  cmd->add_option("--exit-choice", r.exit_choice,
                  "exit of a vehicle that names none: uniform or nearest (to its entry)")
      ->capture_default_str();
}

struct DemandCommandOptions {
  DemandOptions demand;
  std::string out_file;
  bool quiet = false;
};

int run_demand(const DemandCommandOptions& o) {
  const parking::DemandRequest r = o.demand.given();
  const GridMap map = GridMap::read(r.lot_file);
  OutputFiles out;
  out.reserve(o.out_file, "--out");
  const parking::LotDemand d = parking::make_lot_demand(r, map);
  out.add(o.out_file, parking::arrivals_csv(d.arrivals, d.ports));
  out.commit();
  if (!o.quiet) {
    std::cout << fmt::format("afada parking demand {}: {} arrivals, {}\n  wrote {}\n", r.lot_file, d.arrivals.size(),
                             d.description, o.out_file);
  }
  return 0;
}

void add_demand_command(CLI::App& parking, int& exit_code) {
  const auto [cmd, o] = add_command<DemandCommandOptions>(
      parking, "demand",
      "Write the arrivals at a lot as CSV: Poisson arrivals with dwell times, or a SUMO route file's", exit_code,
      run_demand);
  add_demand_options(cmd, o->demand);
  cmd->add_option("--out", o->out_file, "CSV file: id,t_s,entry,exit,dwell_s,entry_cell,exit_cell")->required();
  add_quiet_flag(cmd, o->quiet);
}

// ---- native: SUMO's own parking ------------------------------------------------------

struct NativeOptions {
  DemandOptions demand;
  parking::NativeParams params;
  std::string target = "random";
  bool invisible = false;
  std::string out_dir;
  bool quiet = false;
};

std::string native_summary(const parking::NativeMetrics& m, const std::string& dir) {
  return fmt::format(
      "  served {} of {} ({} in the lot, {} waiting to enter at the end), {:.1f} per hour\n"
      "  time to find a bay: mean {:.1f} s, p95 {:.1f} s; to the exit: mean {:.1f} s\n"
      "  insertion delay: mean {:.1f} s, max {:.1f} s; up to {} waiting to enter\n"
      "  bays occupied: mean {:.1f} of {} ({:.1f} in the second half), max {}; teleports {}, collisions {}, wall "
      "{:.1f} s\n"
      "  wrote {}/metrics.json, timeline.csv and SUMO's files (replay: sumo-gui -c {}/native.sumocfg)\n",
      m.served, m.arrivals, m.inside_at_end, m.queued_at_end, m.throughput_per_h, m.search_s.mean, m.search_s.p95,
      m.exit_s.mean, m.depart_delay_s.mean, m.depart_delay_s.max, m.max_waiting_to_enter, m.mean_parked, m.bays,
      m.mean_parked_second_half, m.max_parked, m.teleports, m.collisions, m.wall_s, dir, dir);
}

// SUMO's last words, from its log in `dir` (empty if it wrote none).
std::string sumo_log_end(const std::filesystem::path& dir) {
  std::ifstream in(dir / "sumo.log", std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return last_lines(text.str());
}

int run_native_command(NativeOptions o) {
  const parking::DemandRequest r = o.demand.given();
  const GridMap map = GridMap::read(r.lot_file);
  o.params.target = parking::parse_initial_target(o.target, "command line: --target");
  o.params.visible = !o.invisible;
  o.params.seed = r.seed;
  parking::check_native_params(o.params);
  const parking::LotDemand d = parking::make_lot_demand(r, map);
  // SUMO writes into a scratch folder beside --out, put in its place only when the
  // run is complete and sound (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  folder.refuse_input_inside(r.lot_file, "the lot");
  const parking::NativeRun run{folder.path(), std::filesystem::path(r.lot_file).stem().string(), d.description,
                               d.end_s};
  const parking::NativeMetrics m = parking::run_native(map, r.lot_file, d.arrivals, o.params, run);
  if (!m.problem.empty()) {
    // The folder goes with the scratch: --out keeps what it held.
    const std::string log = sumo_log_end(folder.path());
    std::cerr << "afada parking native: " << m.problem << (log.empty() ? "" : "\nsumo.log ends:\n" + log) << '\n';
    return 1;
  }
  folder.commit();
  if (!o.quiet) {
    std::cout << fmt::format("afada parking native {}: {} arrivals, {}\n", r.lot_file, d.arrivals.size(), d.description)
              << native_summary(m, o.out_dir);
  }
  return 0;
}

void add_native_command(CLI::App& parking, int& exit_code) {
  const auto [cmd, o] = add_command<NativeOptions>(
      parking, "native",
      "Simulate a lot and its arrivals with SUMO's own parking only (parkingArea per bay, parking search by "
      "rerouters, SUMO's right of way): the baseline of docs/parking-native.md",
      exit_code, run_native_command);
  add_demand_options(cmd, o->demand);
  cmd->add_option("--out", o->out_dir, "folder for SUMO's files and outputs, metrics.json, timeline.csv")->required();
  cmd->add_option("--target", o->target, "first target bay: random or nearest (to the entry)")->capture_default_str();
  cmd->add_option("--alternatives", o->params.alternatives, "bays each rerouter offers, nearest first")
      ->capture_default_str();
  cmd->add_flag("--invisible", o->invisible, "rerouters do not know their bays' occupancy (visible=\"false\")");
  cmd->add_flag("--through-bays", o->params.through_bays,
                "keep every move of the afada network: SUMO may then drive through bays as short cuts");
  cmd->add_option("--junctions", o->params.junction_type,
                  "junction type: priority, unregulated (afada's), right_before_left, allway_stop")
      ->capture_default_str();
  cmd->add_option("--step", o->params.step_s, "SUMO's step length, s")->capture_default_str();
  cmd->add_option("--time-to-teleport", o->params.time_to_teleport_s, "SUMO's, s; -1: never")->capture_default_str();
  cmd->add_option("--fcd-every", o->params.fcd_period_s,
                  "also write SUMO's fcd.xml, every FCD_EVERY simulated seconds (0: none), as `afada run "
                  "--fcd-every` does")
      ->capture_default_str();
  cmd->add_option("--drain", o->params.drain_s, "simulated time after the last planned departure from a bay, s")
      ->capture_default_str();
  cmd->add_option("--until", o->params.until_s,
                  "stop the simulation at this time at the latest, s (0: no fixed horizon; to compare with a run "
                  "of fixed length)")
      ->capture_default_str();
  add_quiet_flag(cmd, o->quiet);
}

// ---- compare: afada single- and multi-step, SUMO's own, and a bound --------------

struct CompareOptions {
  DemandOptions demand;
  parking::CompareParams params;
  std::string out_dir;
  bool quiet = false;
};

int run_compare(const CompareOptions& o) {
  parking::CompareParams p = o.params;
  p.demand = o.demand.given();
  parking::ComparePlan plan = parking::plan_compare(p);
  // The rows' folders and the table go into a scratch folder beside --out, put in
  // its place when all four rows are done (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  folder.refuse_input_inside(p.demand.lot_file, "the lot");
  const std::filesystem::path& dir = folder.path();
  OutputFiles out;
  parking::reserve_compare_outputs(out, dir);
  const ProgressLine progress(o.quiet);
  const parking::CompareResult r = parking::run_compare(p, std::move(plan), compare_world(p.backend), dir,
                                                        [&progress](double done, double of) { progress(done, of); });
  parking::add_compare_outputs(out, dir, p, r);
  out.commit();
  folder.commit();
  if (!o.quiet) {
    const std::filesystem::path& shown = folder.target();
    std::cout << parking::compare_md(p, r)
              << fmt::format("\nwrote {} and {}\n", (shown / "compare.md").string(), (shown / "compare.json").string());
  }
  return 0;
}

void add_compare_command(CLI::App& parking, int& exit_code) {
  const auto [cmd, o] = add_command<CompareOptions>(
      parking, "compare",
      "One lot and one demand four ways: afada single-step, afada multi-step, SUMO's own parking, and the entry "
      "capacity bound; prints and writes the table",
      exit_code, run_compare);
  parking::CompareParams& p = o->params;
  add_demand_options(cmd, o->demand);
  add_backend_option(cmd, p.backend, "world of the afada runs: sumo (libsumo) or grid");
  cmd->add_option("--drain", p.drain_s, "simulated time after the demand window, s")->capture_default_str();
  add_rule_option(cmd, p.rule,
                  "traffic rule of the afada rows: inherit (priority inheritance with bay booking, the default; "
                  "docs/reservation-protocol.md), priority, or random (the paper's)");
  cmd->add_flag("--fixed-exits", p.fixed_exits,
                "afada vehicles leave by the demand's exits, as SUMO's do (default: by the exit the cells find "
                "nearest the bay)");
  cmd->add_option("--out", o->out_dir, "folder: compare.md, compare.json, and each run's folder")->required();
  add_memory_option(cmd, p.max_memory);
  add_quiet_flag(cmd, o->quiet);
}

}  // namespace

void add_parking_command(CLI::App& app, int& exit_code) {
  CLI::App* parking = app.add_subcommand("parking", "Parking lots for the automated-parking application");
  parking->require_subcommand(1);
  add_generate_command(*parking, exit_code);
  add_demand_command(*parking, exit_code);
  add_native_command(*parking, exit_code);
  add_compare_command(*parking, exit_code);
  add_capacity_commands(*parking, exit_code);
}

}  // namespace afada
