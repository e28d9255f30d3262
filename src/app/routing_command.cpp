#include "app/routing_command.hpp"

#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <iostream>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "app/progress.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "core/topology.hpp"
#include "sim/routing_report.hpp"

namespace afada {

namespace {

constexpr double kMaxTimeS = 1e9;  // about 31 years of simulated time

struct RoutingOptions {
  std::string map_file;
  std::uint64_t seed = 1;
  double until_s = -1.0;  // < 0: auto
  // Scripted events in command-line order (events at one instant apply in that order).
  std::vector<std::pair<ScriptedEvent::Kind, std::string>> events;
  double loss = 0.0;
  double duplication = 0.0;
  double latency_s = ChannelParams{}.latency_s;
  double jitter_s = 0.0;
  int max_diameter = 0;
  bool corrupt = false;
  std::string recovery = "keep";
  double routing_period_s = 2.0;
  double heartbeat_period_s = 3.0;
  double heartbeat_timeout_s = 10.0;
  std::string dump_tables;
  std::string json;
  bool one_thread = false;  // the recomputes on the calling thread, not a second one
  bool quiet = false;
  MemoryLimit max_memory;
  std::string destinations = "all";  // all, or how many cells to route to (drawn from the seed)
};

// --destinations: nullopt for all, else the count (1 up to the map's cells).
std::optional<std::size_t> destination_count(const RoutingOptions& o, const GridMap& map) {
  if (o.destinations == "all") return std::nullopt;
  std::size_t n = 0;
  const char* end = o.destinations.data() + o.destinations.size();
  const auto [ptr, ec] = std::from_chars(o.destinations.data(), end, n);
  if (ec != std::errc() || ptr != end || n == 0 || n > map.cell_count()) {
    throw InputError("command line", 0,
                     fmt::format("--destinations {}: expected all or a whole number of cells from 1 to the map's {}",
                                 o.destinations, map.cell_count()));
  }
  return n;
}

RoutingRunConfig build_config(const RoutingOptions& o, const GridMap& map) {
  RoutingRunConfig c;
  auto& n = c.network;
  n.seed = o.seed;
  n.channel = {o.latency_s, o.jitter_s, o.loss, o.duplication};
  n.max_diameter = static_cast<std::uint16_t>(o.max_diameter);
  n.corrupt_start = o.corrupt;
  n.recovery = o.recovery == "empty"     ? RecoveryState::Empty
               : o.recovery == "corrupt" ? RecoveryState::Corrupt
                                         : RecoveryState::Keep;
  n.routing_period_s = o.routing_period_s;
  n.heartbeat_period_s = o.heartbeat_period_s;
  n.heartbeat_timeout_s = o.heartbeat_timeout_s;
  n.routing_threads = o.one_thread ? 1 : 2;
  const std::string source = "command line";
  std::vector<ScriptedEvent> events;
  for (const auto& [kind, text] : o.events) {
    events.push_back(parse_scripted_event(kind, text, source));
    if (events.back().t_s > kMaxTimeS) {
      throw InputError(source, 0, fmt::format("--{} {}: times go up to {} s", kind_name(kind), text, kMaxTimeS));
    }
  }
  c.events = validate_events(map, std::move(events), source);
  if (o.until_s >= 0.0) {
    c.until_s = o.until_s;
    if (!c.events.empty() && c.events.back().t_s > o.until_s) {
      throw InputError(
          source, 0,
          fmt::format("--until {}: a scripted event happens later, at t = {} s", o.until_s, c.events.back().t_s));
    }
  }
  if (n.heartbeat_timeout_s <= n.heartbeat_period_s) {
    throw InputError(source, 0,
                     fmt::format("--heartbeat-timeout {} must be longer than --heartbeat-period {}",
                                 n.heartbeat_timeout_s, n.heartbeat_period_s));
  }
  return c;
}

int run_routing(const RoutingOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  const GridMap map = GridMap::read(o.map_file);
  const std::optional<std::size_t> destinations = destination_count(o, map);
  check_routing_memory(map, o.max_memory, o.map_file, 0, "", destinations);
  RoutingRunConfig config = build_config(o, map);
  if (destinations) config.network.destinations = random_destinations(map, *destinations, o.seed);
  OutputFiles out;
  if (!o.json.empty()) out.reserve(o.json, "--json");
  if (!o.dump_tables.empty()) out.reserve(o.dump_tables, "--dump-tables");

  MapStats stats;
  if (destinations) {
    // Restricted tables need no diameter (D comes from the routes to the
    // destinations), which is a BFS from every cell: minutes on a large map.
    const Topology topology(map);
    stats = {topology.vertex_count(), topology.link_count(), topology.move_count(), -1};
  } else {
    // A BFS from every cell: seconds on a large map.
    const ProgressLine progress(o.quiet);
    const Topology topology(map);
    stats = topology.stats([&progress](std::size_t done, std::size_t total) {
      progress.step("the map's diameter: BFS from", done, total, "cells");
    });
  }
  RoutingRun run(map, stats, std::move(config));
  {
    const ProgressLine progress(o.quiet);
    // Seconds on a large map, before the first round.
    progress.note(destinations ? "the ground truth: a BFS to every destination"
                               : "the ground truth: a BFS from every cell");
    run.run([&progress](double now, double horizon) { progress(now, horizon); });
  }

  RoutingReportInfo info;
  info.map_file = o.map_file;
  info.max_diameter_defaulted = o.max_diameter == 0;
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!o.json.empty()) out.add(o.json, routing_report(run, info).dump(2) + "\n");
  if (!o.dump_tables.empty()) out.add(o.dump_tables, routing_tables_csv(run.network()));
  out.commit();
  if (!o.quiet) std::cout << routing_summary(run, info);
  return 0;
}

// A number option in [lo, hi] of RoutingOptions, its default shown.
struct NumberOption {
  const char* name;
  double RoutingOptions::*value;
  const char* help;
  double lo, hi;
};

void add_number_options(CLI::App* cmd, RoutingOptions& o, const std::vector<NumberOption>& options) {
  for (const NumberOption& n : options) {
    cmd->add_option(n.name, o.*n.value, n.help)->check(finite_range(n.lo, n.hi))->capture_default_str();
  }
}

// The channel's faults.
void add_channel_options(CLI::App* cmd, RoutingOptions& o) {
  add_number_options(
      cmd, o,
      {{"--loss", &RoutingOptions::loss, "probability that a message is lost", 0.0, 1.0},
       {"--duplication", &RoutingOptions::duplication, "probability that a message is delivered twice", 0.0, 1.0},
       {"--latency", &RoutingOptions::latency_s, "fixed one-way message delay, seconds", 0.0, 60.0},
       {"--latency-jitter", &RoutingOptions::jitter_s, "extra delay, uniform in [0, S] seconds (reorders messages)",
        0.0, 60.0}});
}

// Algorithm 1's periods and the heartbeat timeout.
void add_timing_options(CLI::App* cmd, RoutingOptions& o) {
  add_number_options(
      cmd, o,
      {{"--routing-period", &RoutingOptions::routing_period_s, "seconds between a cell's broadcasts", 0.001, 3600.0},
       {"--heartbeat-period", &RoutingOptions::heartbeat_period_s, "seconds between heartbeats", 0.001, 3600.0},
       {"--heartbeat-timeout", &RoutingOptions::heartbeat_timeout_s, "silence after which a neighbour is dropped",
        0.001, 36000.0}});
}

}  // namespace

void add_routing_command(CLI::App& app, int& exit_code) {
  const auto [cmd, o] = add_command<RoutingOptions>(
      app, "routing", "Run the cells' self-stabilizing routing (Algorithm 1) on a map and measure convergence",
      exit_code, run_routing);
  cmd->add_option("MAP", o->map_file, "movingai .map or afada map file")->required()->check(CLI::ExistingFile);
  add_seed_option(
      cmd, "--seed", [o](std::uint64_t s) { o->seed = s; }, "master seed of the run")
      ->default_str("1");
  cmd->add_option("--until", o->until_s,
                  "simulated seconds to run; default: until the tables have been correct for a heartbeat timeout "
                  "and two rounds after the last event, at most timeout + (4D + 20) / (1 - loss) rounds of (period + "
                  "latency + jitter) after it")
      ->check(finite_range(0.0, kMaxTimeS));
  auto event_option = [&](const char* name, ScriptedEvent::Kind kind, const char* help) {
    cmd->add_option_function<std::vector<std::string>>(
           name,
           [o, kind](const std::vector<std::string>& texts) {
             for (const auto& t : texts) o->events.emplace_back(kind, t);
           },
           help)
        ->trigger_on_parse();  // called per occurrence: keeps the command-line order
  };
  event_option("--add", ScriptedEvent::Kind::Add, "add a cell at X,Y at time T, written X,Y@T (repeatable)");
  event_option("--remove", ScriptedEvent::Kind::Remove, "remove the cell at X,Y at time T: X,Y@T (repeatable)");
  event_option("--crash", ScriptedEvent::Kind::Crash, "crash the cell at X,Y at time T: X,Y@T (repeatable)");
  event_option("--recover", ScriptedEvent::Kind::Recover,
               "recover the crashed cell at X,Y at time T: X,Y@T (repeatable)");
  add_channel_options(cmd, *o);
  cmd->add_option("--max-diameter", o->max_diameter,
                  "D of Algorithm 1: entries >= D are ignored; default 2 * (map diameter) + 2")
      ->check(CLI::Range(1, 8190));
  cmd->add_flag("--corrupt", o->corrupt,
                "start every cell from random garbage tables (including ids that hold no cell)");
  cmd->add_option("--recovery-state", o->recovery, "what a crashed cell keeps when it recovers")
      ->check(CLI::IsMember({"keep", "empty", "corrupt"}))
      ->capture_default_str();
  add_timing_options(cmd, *o);
  cmd->add_option("--dump-tables", o->dump_tables,
                  "write the final tables as CSV (cell_x,cell_y,dest_x,dest_y,dist,next_x,next_y)");
  cmd->add_option("--json", o->json, "write the JSON report here");
  cmd->add_flag("--one-thread", o->one_thread,
                "recompute the cells' tables on the calling thread instead of beside the events on a second one; "
                "the same results, slower on a machine with two cores or more");
  cmd->add_option("--destinations", o->destinations,
                  "route to all cells, or to N cells of the map drawn from the seed: only those advertise "
                  "themselves, the others relay (destination-restricted tables, docs/routing.md)")
      ->capture_default_str();
  add_memory_option(cmd, o->max_memory);
  add_quiet_flag(cmd, o->quiet);
}

}  // namespace afada
