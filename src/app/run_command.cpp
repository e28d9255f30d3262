#include "app/run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "app/progress.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "experiments/run_record.hpp"
#include "sumo/sumo_backend.hpp"
#include "sumo/sumo_pictures.hpp"

namespace afada {

namespace {

struct RunOptions {
  std::string scenario_file;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::string backend;
  bool quiet = false;
  double screenshots_s = 0.0;  // > 0: a frame every so many simulated seconds, and a GIF
  bool gui = false;            // a live sumo-gui through libtraci
  bool traci = false;          // `sumo` through libtraci rather than libsumo
  double fcd_every_s = 0.0;    // > 0: fcd.xml only every so many seconds
  std::optional<double> sumo_step_s;
  bool one_thread = false;  // the cells' events after SUMO's step, not beside it
  MemoryLimit max_memory;
};

// The scenario with the command line's overrides; SUMO is the default backend
// (this build has it), the grid when asked for.
Scenario load_scenario(const RunOptions& o) {
  Scenario scenario = read_scenario(o.scenario_file, o.max_memory);
  if (o.seed) scenario.seed = *o.seed;
  if (o.sumo_step_s) {
    if (!whole_milliseconds(*o.sumo_step_s)) {
      throw InputError("--sumo-step", 0, "expected whole milliseconds (SUMO's clock), e.g. 0.1 or 0.25");
    }
    scenario.sumo_step_s = *o.sumo_step_s;
  }
  if (!o.backend.empty()) {
    scenario.backend = parse_backend(o.backend, "--backend");
  } else if (!scenario.backend_given) {
    scenario.backend = Backend::Sumo;
  }
  finalize_scenario(scenario);
  const bool pictures = o.screenshots_s > 0.0;
  if ((pictures || o.gui || o.traci) && scenario.backend != Backend::Sumo) {
    throw InputError(pictures ? "--screenshots"
                     : o.gui  ? "--gui"
                              : "--traci",
                     0, "this needs SUMO: use --backend sumo (or backend: sumo)");
  }
  if (scenario.backend == Backend::Sumo) sumo::check_sumo_network(scenario);
  return scenario;
}

// What the run printed when done: where its files are.
struct RunPrint {
  std::string summary;  // the run's and the backend's lines
  bool lot = false;
  bool on_sumo = false;
  std::optional<sumo::Pictures> frames;
};

void print_run(const RunPrint& p, const std::filesystem::path& shown) {
  std::cout << p.summary;
  std::cout << fmt::format("  wrote {} and {}\n", (shown / "metrics.json").string(), (shown / "moves.csv").string());
  if (p.lot) {
    std::cout << fmt::format("  occupancy over time: {} and {}\n", (shown / "occupancy.csv").string(),
                             (shown / "occupancy.svg").string());
  }
  if (p.on_sumo) {
    std::cout << fmt::format("  SUMO outputs, network and replay in {} (sumo-gui -c {})\n", shown.string(),
                             (shown / "replay.sumocfg").string());
  }
  if (p.frames) {
    std::cout << fmt::format("  pictures: {} frames in {}, animation {}\n", p.frames->frames,
                             (shown / "frames").string(), (shown / p.frames->gif.filename()).string());
  }
}

void run_with_progress(TrafficRun& run, bool quiet) {
  const ProgressLine progress(quiet);
  progress.note("warm-up: the cells route before the vehicles start");  // then the scenario's clock
  run.run([&progress](double now, double limit) { progress(now, limit); });
}

int run_scenario(const RunOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  Scenario scenario = load_scenario(o);
  const bool pictures = o.screenshots_s > 0.0;
  // Everything goes into a scratch folder beside --out, put in its place only when
  // the run is complete (src/core/output_files.hpp): SUMO's own files too.
  OutputFolder folder(o.out_dir, "--out");
  folder.refuse_input_inside(o.scenario_file, "the scenario");
  folder.refuse_input_inside(scenario.map_file, "the map");
  const std::filesystem::path& dir = folder.path();
  OutputFiles out;
  reserve_run_record(out, dir, scenario, "--out");

  // The SUMO backend writes its network and SUMO's own outputs into DIR as it runs.
  sumo::SumoWorldParams sumo_params;
  TrafficRun::WorldFactory factory;
  // Pictures and --gui: the same run drives sumo-gui through libtraci.
  sumo::PictureOptions shots;
  shots.every_s = o.screenshots_s;
  sumo_params.fcd_period_s = o.fcd_every_s;
  sumo_params.two_threads = !o.one_thread;
  if (pictures || o.gui) {
    sumo_params.session = sumo::gui_session(!o.gui, shots);
    if (o.gui) sumo_params.realtime = 1.0;
  } else if (o.traci) {
    sumo_params.session.client = sumo::Client::Traci;
  }
  if (scenario.backend == Backend::Sumo) factory = sumo::prepare_sumo(scenario, dir, true, sumo_params);
  auto run_ptr = std::make_unique<TrafficRun>(std::move(scenario), factory);
  TrafficRun& run = *run_ptr;
  sumo::SumoWorld* const sumo_world = sumo::sumo_world(run);  // the run's, null on the grid
  const bool on_sumo = sumo_world != nullptr;
  if (pictures || o.gui) sumo::show_cells(*sumo_world, run.network());
  if (pictures) sumo_world->view().take_frames({shots.every_s, dir / "frames", shots.width, shots.height});
  run_with_progress(run, o.quiet);

  TrafficReportInfo info;
  info.scenario_file = o.scenario_file;
  if (on_sumo) info.backend = sumo::backend_report(*sumo_world, run.warmup_s());
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (on_sumo) info.wall_extra = sumo_world->wall_table(info.wall_seconds);
  const RunRecord record = run_record(run, info);
  add_run_record(out, dir, run, record);
  out.commit();
  const std::string backend_line = on_sumo ? sumo::backend_summary(*sumo_world) : std::string();
  if (on_sumo) sumo_world->replay().write(dir, "network.net.xml");
  RunPrint print{run_summary(run, info, record) + backend_line, record.parking, on_sumo, std::nullopt};
  run_ptr.reset();  // closes SUMO, which finishes its own files
  if (pictures) print.frames = sumo::make_animation(dir, shots);
  folder.commit();
  if (!o.quiet) print_run(print, folder.target());
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  const auto [cmd, o] = add_command<RunOptions>(
      app, "run", "Run a traffic scenario: cells guide map-less vehicles with the reservation protocol", exit_code,
      run_scenario);
  cmd->add_option("SCENARIO", o->scenario_file, "YAML scenario file (docs/scenario-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out_dir,
                  "folder for metrics.json and moves.csv; with the SUMO backend also the network, fcd.xml, "
                  "tripinfo.xml, summary.xml, statistics.xml and collisions.xml. Written whole when the run is "
                  "complete: it replaces an earlier afada output folder, never a folder of other files")
      ->required();
  add_seed_option(
      cmd, "--seed", [o](std::uint64_t s) { o->seed = s; }, "master seed; overrides the scenario's");
  cmd->add_option("--backend", o->backend,
                  "world backend: sumo (libsumo, the default) or grid (built in, fast); overrides the scenario's")
      ->check(CLI::IsMember({"grid", "sumo"}));
  cmd->add_option("--screenshots", o->screenshots_s,
                  "with --backend sumo: a PNG every EVERY_S simulated seconds (sumo-gui under xvfb-run, through "
                  "libtraci, cells coloured by state) in DIR/frames, and DIR/run.gif")
      ->check(finite_range(0.1, 3600.0));
  cmd->add_flag("--gui", o->gui,
                "with --backend sumo: drive a live sumo-gui on your display through libtraci (TraCI), cells "
                "coloured by state, at real time after the warm-up; it closes at the end (replay with sumo-gui -c "
                "DIR/replay.sumocfg)");
  cmd->add_flag("--traci", o->traci,
                "with --backend sumo: run `sumo` as a separate process driven through libtraci (TraCI socket) "
                "instead of libsumo in process; the same run, slower (--gui and --screenshots always use it)");
  cmd->add_option("--fcd-every", o->fcd_every_s,
                  "with --backend sumo: write fcd.xml and summary.xml only every FCD_EVERY simulated seconds (a big "
                  "run's FCD every step runs to gigabytes, and SUMO's summary walks every vehicle at every step it "
                  "writes; the replay is then checked only at those times)")
      ->check(finite_range(0.1, 3600.0));
  cmd->add_option("--sumo-step", o->sumo_step_s,
                  "with --backend sumo: SUMO's step length in seconds (default 0.1, or the scenario's sumo_step_s); "
                  "longer steps run faster, and moves end on a coarser clock")
      ->check(finite_range(0.01, 1.0));
  cmd->add_flag("--one-thread", o->one_thread,
                "with --backend sumo: run the cells' events after each SUMO step instead of beside it on a second "
                "thread; the same results, slower on a machine with two cores or more");
  add_memory_option(cmd, o->max_memory);
  add_quiet_flag(cmd, o->quiet);
}

}  // namespace afada
