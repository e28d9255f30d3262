#include "app/parking_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/capacity_command.hpp"
#include "app/cli_checks.hpp"
#include "app/progress.hpp"
#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "parking/capacity_study.hpp"
#include "parking/lot_generator.hpp"
#include "parking/parking_report.hpp"
#include "parking/sumo_native.hpp"
#include "sim/demand.hpp"
#include "sumo/sumo_backend.hpp"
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
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = parking.add_subcommand(
      "generate",
      "Write a parking lot as an afada map: rows of bays on both sides of aisles, in one of four layouts "
      "(parking/README.md)");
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
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  cmd->callback([o, &exit_code] { exit_code = run_generate(*o); });
}

// ---- demand: shared by `demand` and `native` --------------------------------------

struct DemandOptions {
  std::string lot_file;
  double rate_per_h = 0.0;
  double hours = 1.0;
  std::string dwell = parking::dwell_text(parking::DwellSpec{});
  std::uint64_t seed = 1;
  std::string routes_file;
  std::string entry_choice = "uniform";
  std::string exit_choice = "uniform";
  CLI::Option* rate_opt = nullptr;
};

void add_demand_options(CLI::App* cmd, DemandOptions& o) {
  cmd->add_option("LOT", o.lot_file, "the lot: an afada map with bays, entries and exits")
      ->required()
      ->check(CLI::ExistingFile);
  o.rate_opt = cmd->add_option("--rate", o.rate_per_h, "Poisson arrivals per hour over the whole lot");
  auto* hours = cmd->add_option("--hours", o.hours, "arrivals during this many hours")->capture_default_str();
  cmd->add_option("--dwell", o.dwell,
                  "dwell in a bay, s: fixed:S, exp:MEAN, uniform:MIN:MAX or lognormal:MEAN:SIGMA (also for route-file "
                  "vehicles without a stop duration)")
      ->capture_default_str();
  add_seed_option(
      cmd, "--seed", [&o](std::uint64_t s) { o.seed = s; }, "master seed of every random choice")
      ->default_str("1");
  cmd->add_option("--routes", o.routes_file, "arrivals from a SUMO route file (<vehicle>, <trip>, <flow>) instead")
      ->check(CLI::ExistingFile)
      ->excludes(o.rate_opt)
      ->excludes(hours);
  cmd->add_option("--entry-choice", o.entry_choice, "entry of a vehicle that names none: uniform or round-robin")
      ->capture_default_str();
  cmd->add_option("--exit-choice", o.exit_choice,
                  "exit of a vehicle that names none: uniform or nearest (to its entry)")
      ->capture_default_str();
}

struct Demand {
  std::vector<parking::Arrival> arrivals;
  parking::LotPorts ports;
  std::string description;  // how it was made, all parameters
  double end_s = 0.0;       // the demand window [0, end_s)
};

Demand make_demand(const DemandOptions& o, const GridMap& map) {
  parking::DemandDef def;
  def.rate_per_h = o.rate_per_h;
  def.duration_s = o.hours * 3600.0;
  def.dwell = parking::parse_dwell(o.dwell, "command line: --dwell");
  def.entry_choice = parking::parse_entry_choice(o.entry_choice, "command line: --entry-choice");
  def.exit_choice = parking::parse_exit_choice(o.exit_choice, "command line: --exit-choice");
  def.seed = o.seed;
  Demand d;
  d.ports = parking::lot_ports(map, o.lot_file);
  const std::string common =
      fmt::format("dwell {}, entries {}, exits {}, seed {}", parking::dwell_text(def.dwell),
                  parking::to_string(def.entry_choice), parking::to_string(def.exit_choice), def.seed);
  if (!o.routes_file.empty()) {
    d.arrivals = parking::read_route_file(o.routes_file, def, d.ports);
    d.end_s = d.arrivals.back().t_s;
    d.description = fmt::format("route file {} ({} where it says nothing)", o.routes_file, common);
    return d;
  }
  if (o.rate_opt->count() == 0) throw InputError("command line", 0, "--rate: required (or give --routes FILE)");
  parking::check_demand_def(def);
  d.arrivals = parking::poisson_arrivals(def, d.ports);
  d.end_s = def.duration_s;
  d.description = fmt::format("Poisson {}/h for {} h, {}", def.rate_per_h, o.hours, common);
  return d;
}

struct DemandCommandOptions {
  DemandOptions demand;
  std::string out_file;
  bool quiet = false;
};

int run_demand(const DemandCommandOptions& o) {
  const GridMap map = GridMap::read(o.demand.lot_file);
  OutputFiles out;
  out.reserve(o.out_file, "--out");
  const Demand d = make_demand(o.demand, map);
  out.add(o.out_file, parking::arrivals_csv(d.arrivals, d.ports));
  out.commit();
  if (!o.quiet) {
    std::cout << fmt::format("afada parking demand {}: {} arrivals, {}\n  wrote {}\n", o.demand.lot_file,
                             d.arrivals.size(), d.description, o.out_file);
  }
  return 0;
}

void add_demand_command(CLI::App& parking, int& exit_code) {
  auto o = std::make_shared<DemandCommandOptions>();
  CLI::App* cmd = parking.add_subcommand(
      "demand", "Write the arrivals at a lot as CSV: Poisson arrivals with dwell times, or a SUMO route file's");
  add_demand_options(cmd, o->demand);
  cmd->add_option("--out", o->out_file, "CSV file: id,t_s,entry,exit,dwell_s,entry_cell,exit_cell")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  cmd->callback([o, &exit_code] { exit_code = run_demand(*o); });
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

int run_native_command(NativeOptions o) {
  const GridMap map = GridMap::read(o.demand.lot_file);
  o.params.target = parking::parse_initial_target(o.target, "command line: --target");
  o.params.visible = !o.invisible;
  o.params.seed = o.demand.seed;
  parking::check_native_params(o.params);
  const Demand d = make_demand(o.demand, map);
  // SUMO writes into a scratch folder beside --out, put in its place only when the
  // run is complete and sound (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  folder.refuse_input_inside(o.demand.lot_file, "the lot");
  const parking::NativeRun run{folder.path(), std::filesystem::path(o.demand.lot_file).stem().string(), d.description,
                               d.end_s};
  const parking::NativeMetrics m = parking::run_native(map, o.demand.lot_file, d.arrivals, o.params, run);
  if (!m.problem.empty()) {
    // The folder goes with the scratch: --out keeps what it held. SUMO's last
    // words say why.
    std::ifstream in(folder.path() / "sumo.log", std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const std::string log = last_lines(text.str());
    std::cerr << "afada parking native: " << m.problem << (log.empty() ? "" : "\nsumo.log ends:\n" + log) << '\n';
    return 1;
  }
  folder.commit();
  if (!o.quiet) {
    std::cout << fmt::format("afada parking native {}: {} arrivals, {}\n", o.demand.lot_file, d.arrivals.size(),
                             d.description)
              << native_summary(m, o.out_dir);
  }
  return 0;
}

void add_native_command(CLI::App& parking, int& exit_code) {
  auto o = std::make_shared<NativeOptions>();
  CLI::App* cmd = parking.add_subcommand(
      "native",
      "Simulate a lot and its arrivals with SUMO's own parking only (parkingArea per bay, parking search by "
      "rerouters, SUMO's right of way): the baseline of docs/parking-native.md");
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
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  cmd->callback([o, &exit_code] { exit_code = run_native_command(*o); });
}

// ---- compare: afada single- and multi-step, SUMO's own, and a bound --------------

// The afada rows' runs last the demand window and --drain, at most this long (a
// scenario's duration_s).
constexpr double kMaxCompareTimeS = 1e9;

struct CompareOptions {
  DemandOptions demand;
  std::string backend = "sumo";
  double drain_s = 3600.0;
  bool fixed_exits = false;       // afada vehicles keep the demand's exits (else: the one nearest the bay)
  std::string rule = parking::default_afada_rule();  // the afada rows' traffic rule (a scenario's protocol.tie_break)
  std::string out_dir;
  bool quiet = false;
  MemoryLimit max_memory;
};

struct CompareRow {
  std::string method;
  std::size_t arrivals = 0, served = 0;
  double served_per_h = 0.0;  // services completed in the demand window, per hour of it
  std::optional<double> search_mean_s, queue_mean, queue_max;
  std::string jams;        // deadlocks and stuck vehicles, or teleports
  std::string collisions;  // by each oracle
  double wall_s = 0.0;
};

// The lot as a scenario whose `parking:` section makes the same arrivals (same
// seed, rate, dwell and choices) as the native run. Made for both afada rows
// before either runs: the options it is made of were checked by then.
Scenario afada_scenario(const CompareOptions& o, const Demand& d, bool multi) {
  const std::filesystem::path lot = std::filesystem::absolute(o.demand.lot_file);
  std::string yaml = fmt::format("name: compare-{}\nmap: '{}'\nseed: {}\nduration_s: {}\n", multi ? "multi" : "single",
                                 lot.string(), o.demand.seed, d.end_s + o.drain_s);
  yaml += fmt::format("protocol: {{reservation: {}, tie_break: {}}}\n", multi ? "multi" : "single", o.rule);
  yaml += fmt::format("parking: {{search: gradient, dwell: '{}', entry_choice: {}, exit_choice: {}, ", o.demand.dwell,
                      o.demand.entry_choice, o.fixed_exits ? o.demand.exit_choice : std::string("any"));
  yaml += o.demand.routes_file.empty()
              ? fmt::format("rate_per_h: {}, duration_s: {}}}\n", o.demand.rate_per_h, o.demand.hours * 3600.0)
              : fmt::format("routes: '{}'}}\n", std::filesystem::absolute(o.demand.routes_file).string());
  Scenario s = parse_scenario(yaml, "afada parking compare", lot.parent_path(), o.max_memory);
  s.backend = o.backend;
  return s;
}

// One afada run of the demand; its metrics.json goes to `out` (written with the
// comparison's own files, all or nothing).
CompareRow afada_row(const CompareOptions& o, const Demand& d, Scenario s, bool multi, const std::filesystem::path& dir,
                     OutputFiles& out) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto backend = std::make_shared<sumo::SumoBackend>();
  TrafficRun::WorldFactory factory;
  if (o.backend == "sumo") factory = sumo::prepare_sumo(s, dir, false, backend);
  TrafficRun run(std::move(s), factory);
  run.run();
  CompareRow r;
  r.method = multi ? "afada multi-step" : "afada single-step";
  if (o.rule != parking::default_afada_rule()) r.method += fmt::format(" ({})", o.rule);
  const nlohmann::ordered_json m = parking::parking_metrics(run);
  r.arrivals = m["arrivals"].get<std::size_t>();
  const auto outcomes = run.outcomes();
  r.served = m["served"].get<std::size_t>();
  std::size_t in_window = 0;
  for (const VehicleOutcome& v : outcomes) {
    if (v.bay && v.done && v.done_s && *v.done_s < d.end_s) ++in_window;
  }
  r.served_per_h = static_cast<double>(in_window) / (d.end_s / 3600.0);
  if (m["time_to_find_bay_s"]["n"].get<std::size_t>() > 0) r.search_mean_s = m["time_to_find_bay_s"]["mean"];
  r.queue_mean = m["entry_queue"]["mean"].get<double>();
  r.queue_max = m["entry_queue"]["max"].get<double>();
  std::size_t stuck = 0;
  for (const VehicleOutcome& v : outcomes) stuck += v.no_progress ? 1 : 0;
  r.jams = fmt::format("{} deadlocks, {} stuck", run.deadlocks().deadlocks().size(), stuck);
  r.collisions = fmt::format("{}", run.safety().collisions());
  if (backend->world != nullptr) {
    r.collisions += fmt::format(" / {} / {}", backend->world->overlaps().size(), backend->world->sumo_collisions());
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.add(dir / "metrics.json", nlohmann::ordered_json{{"parking", m}}.dump(2) + "\n");
  return r;
}

int run_compare(const CompareOptions& o) {
  // Every option is checked before any run, by its own name.
  const GridMap map = GridMap::read(o.demand.lot_file);
  check_routing_memory(map, o.max_memory, o.demand.lot_file, 0, "");
  if (o.backend != "sumo" && o.backend != "grid") throw InputError("command line", 0, "--backend: sumo or grid");
  const Demand d = make_demand(o.demand, map);
  if (!std::isfinite(o.drain_s) || o.drain_s < 0.0 || d.end_s + o.drain_s > kMaxCompareTimeS) {
    throw InputError("command line", 0,
                     fmt::format("--drain {}: expected seconds from 0 to {} (the demand window ends at {} s and a run "
                                 "lasts at most {} s)",
                                 o.drain_s, kMaxCompareTimeS - d.end_s, d.end_s, kMaxCompareTimeS));
  }
  parking::NativeParams np;
  np.seed = o.demand.seed;
  np.drain_s = o.drain_s;
  parking::check_native_params(np);
  std::vector<Scenario> scenarios;
  for (const bool multi : {false, true}) scenarios.push_back(afada_scenario(o, d, multi));

  // The rows' folders and the table go into a scratch folder beside --out, put in
  // its place when all four rows are done (src/core/output_files.hpp).
  OutputFolder folder(o.out_dir, "--out");
  folder.refuse_input_inside(o.demand.lot_file, "the lot");
  const std::filesystem::path& dir = folder.path();
  const std::filesystem::path& shown = folder.target();
  OutputFiles out;
  out.reserve(dir / "compare.md", "--out");
  out.reserve(dir / "compare.json", "--out");
  for (const char* row : {"afada-single", "afada-multi"}) {
    create_output_folder(dir / row, "--out");
    out.reserve(dir / row / "metrics.json", "--out");
  }
  std::vector<CompareRow> rows;
  const ProgressLine progress(o.quiet);
  for (const bool multi : {false, true}) {
    progress(static_cast<double>(rows.size()), 3.0);
    rows.push_back(afada_row(o, d, std::move(scenarios[multi ? 1 : 0]), multi,
                             dir / (multi ? "afada-multi" : "afada-single"), out));
  }
  progress(2.0, 3.0);
  const auto wall0 = std::chrono::steady_clock::now();
  const parking::NativeMetrics n = parking::run_native(
      map, o.demand.lot_file, d.arrivals, np,
      {dir / "native", std::filesystem::path(o.demand.lot_file).stem().string(), d.description, d.end_s});
  CompareRow native;
  native.method = "SUMO native";
  native.arrivals = static_cast<std::size_t>(n.arrivals);
  native.served = static_cast<std::size_t>(n.served);
  native.served_per_h = n.throughput_per_h;
  if (n.search_s.n > 0) native.search_mean_s = n.search_s.mean;
  native.queue_mean = n.mean_waiting_to_enter;
  native.queue_max = n.max_waiting_to_enter;
  native.jams = fmt::format("{} teleports", n.teleports);
  native.collisions = fmt::format("- / - / {}", n.collisions);
  native.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rows.push_back(native);
  // The bound: an entry lets in at most one vehicle per move time, and nobody is
  // served before arriving (time to find a bay: the first bay next to an entry).
  const double move_s = o.backend == "sumo" ? sumo::move_time_bound_s(sumo::SumoWorldParams{}) : 1.0;
  CompareRow bound;
  bound.method = "bound (entry capacity)";
  bound.arrivals = d.arrivals.size();
  bound.served_per_h = std::min(static_cast<double>(d.arrivals.size()) / (d.end_s / 3600.0),
                                static_cast<double>(d.ports.entries.size()) * 3600.0 / move_s);
  bound.search_mean_s = move_s;
  bound.queue_mean = 0.0;
  bound.queue_max = 0.0;
  bound.jams = "-";
  bound.collisions = "-";
  rows.push_back(bound);

  const auto opt = [](const std::optional<double>& v, const char* f) {
    return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
  };
  std::string md = fmt::format(
      "# afada parking compare: {}\n\n{} arrivals, {}; backend {} for afada; afada's exits: {}; "
      "served per hour of the demand window ({:.0f} s).\n\n",
      o.demand.lot_file, d.arrivals.size(), d.description, o.backend,
      o.fixed_exits ? "the demand's" : "nearest the bay, as the cells find it", d.end_s);
  md +=
      "| method | served (whole run) | served per hour (demand window) | mean time to find a bay | entry queue mean / "
      "max | deadlocks or "
      "teleports | collisions (afada monitor / our SUMO oracle / SUMO's) | wall |\n"
      "|---|---|---|---|---|---|---|---|\n";
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  for (const CompareRow& r : rows) {
    const std::string served = r.jams == "-" ? "-" : fmt::format("{} of {}", r.served, r.arrivals);
    md += fmt::format("| {} | {} | {:.1f} | {} | {} / {} | {} | {} | {:.1f} s |\n", r.method, served, r.served_per_h,
                      opt(r.search_mean_s, "{:.1f} s"), opt(r.queue_mean, "{:.2f}"), opt(r.queue_max, "{:.0f}"), r.jams,
                      r.collisions, r.wall_s);
    table.push_back({{"method", r.method},
                     {"arrivals", r.arrivals},
                     {"served", r.served},
                     {"served_per_h", r.served_per_h},
                     {"search_mean_s", r.search_mean_s ? nlohmann::ordered_json(*r.search_mean_s) : nullptr},
                     {"entry_queue_mean", r.queue_mean ? nlohmann::ordered_json(*r.queue_mean) : nullptr},
                     {"entry_queue_max", r.queue_max ? nlohmann::ordered_json(*r.queue_max) : nullptr},
                     {"jams", r.jams},
                     {"collisions", r.collisions},
                     {"wall_clock_s", r.wall_s}});
  }
  const nlohmann::ordered_json j{{"lot", o.demand.lot_file},
                                 {"afada_exits", o.fixed_exits ? "the demand's" : "nearest the bay (cells)"},
                                 {"demand", d.description},
                                 {"seed", o.demand.seed},
                                 {"backend", o.backend},
                                 {"drain_s", o.drain_s},
                                 {"bound_move_time_s", move_s},
                                 {"rows", table},
                                 {"note", "wall_clock_s is not deterministic"}};
  out.add(dir / "compare.md", md);
  out.add(dir / "compare.json", j.dump(2) + "\n");
  out.commit();
  folder.commit();
  if (!o.quiet) {
    std::cout << md
              << fmt::format("\nwrote {} and {}\n", (shown / "compare.md").string(), (shown / "compare.json").string());
  }
  return 0;
}

void add_compare_command(CLI::App& parking, int& exit_code) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = parking.add_subcommand(
      "compare",
      "One lot and one demand four ways: afada single-step, afada multi-step, SUMO's own parking, and the entry "
      "capacity bound; prints and writes the table");
  add_demand_options(cmd, o->demand);
  cmd->add_option("--backend", o->backend, "world of the afada runs: sumo (libsumo) or grid")
      ->check(CLI::IsMember({"grid", "sumo"}))
      ->capture_default_str();
  cmd->add_option("--drain", o->drain_s, "simulated time after the demand window, s")->capture_default_str();
  cmd->add_option("--rule", o->rule,
                  "traffic rule of the afada rows: inherit (priority inheritance with bay booking, the default; "
                  "docs/reservation-protocol.md), priority, or random (the paper's)")
      ->check(CLI::IsMember({"priority", "random", "inherit"}))
      ->capture_default_str();
  cmd->add_flag("--fixed-exits", o->fixed_exits,
                "afada vehicles leave by the demand's exits, as SUMO's do (default: by the exit the cells find "
                "nearest the bay)");
  cmd->add_option("--out", o->out_dir, "folder: compare.md, compare.json, and each run's folder")->required();
  add_memory_option(cmd, o->max_memory);
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  cmd->callback([o, &exit_code] { exit_code = run_compare(*o); });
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
