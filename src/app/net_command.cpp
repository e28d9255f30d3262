#include "app/net_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/common_options.hpp"
#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada {

namespace {

struct NetOptions {
  std::string map_file;
  std::string out_dir;
  double cell_size_m = sumo::NetworkOptions{}.cell_size_m;
  bool quiet = false;
};

int run_net(const NetOptions& o) {
  const GridMap map = GridMap::read(o.map_file);
  sumo::check_network_cells(map, o.map_file);
  create_output_folder(o.out_dir, "--out");
  sumo::NetworkOptions options;
  options.cell_size_m = o.cell_size_m;
  const std::string stem = std::filesystem::path(o.map_file).stem().string();
  const sumo::NetworkFiles f = sumo::write_network(map, options, o.out_dir, stem);
  if (!o.quiet) {
    std::cout << fmt::format("afada net {}: {} cells as junctions {} m apart\n  wrote {}, {}, {}\n  ({})\n", o.map_file,
                             map.cell_count(), o.cell_size_m, f.nodes.string(), f.edges.string(), f.net.string(),
                             sumo::netconvert_command(f));
  }
  return 0;
}

}  // namespace

void add_net_command(CLI::App& app, int& exit_code) {
  const auto [cmd, o] = add_command<NetOptions>(
      app, "net", "Write a map as a SUMO network: a junction per cell, a one-lane edge per allowed move (netconvert)",
      exit_code, run_net);
  cmd->add_option("MAP", o->map_file, "movingai .map or afada map file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out_dir, "folder for MAP.nod.xml, MAP.edg.xml and MAP.net.xml (created if missing)")
      ->required();
  cmd->add_option("--cell-size", o->cell_size_m, "side of a cell in metres: the length of every edge")
      ->check(finite_range(0.05, 1000.0))
      ->capture_default_str();
  add_quiet_flag(cmd, o->quiet);
}

}  // namespace afada
