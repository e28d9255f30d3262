#include "app/parking_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "core/input_error.hpp"
#include "core/output_files.hpp"
#include "parking/lot_generator.hpp"
#include "sumo/sumo_network.hpp"

namespace afada {

namespace {

struct GenerateOptions {
  int bays = 0;
  int aisles = 0;
  int bays_per_side = 0;
  parking::LotRequest request;  // block, entries, exits; the size options are set only if given
  std::string out_file;
  std::string sumo_dir;
  double cell_size_m = sumo::NetworkOptions{}.cell_size_m;
  bool quiet = false;
  // Which of the size options the user gave.
  CLI::Option* bays_opt = nullptr;
  CLI::Option* aisles_opt = nullptr;
  CLI::Option* per_side_opt = nullptr;
};

int run_generate(GenerateOptions o) {
  if (o.bays_opt->count() > 0) o.request.bays = o.bays;
  if (o.aisles_opt->count() > 0) o.request.aisles = o.aisles;
  if (o.per_side_opt->count() > 0) o.request.bays_per_side = o.bays_per_side;
  const parking::LotDef def = parking::choose_layout(o.request);
  OutputFiles out;
  out.reserve(o.out_file, "--out");
  const std::string text = parking::lot_map_text(def);
  const GridMap map = GridMap::parse(text, o.out_file);
  const parking::LotSize size = parking::lot_size(def);
  // The network first: if netconvert fails, no map is written either.
  std::string sumo_note;
  if (!o.sumo_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.sumo_dir, ec);
    if (ec) throw InputError("--sumo", 0, fmt::format("cannot create the folder {}: {}", o.sumo_dir, ec.message()));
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
      "Write a parking lot as an afada map: bays on both sides of one-way aisles (up, down, ...), cross-aisles "
      "flowing east at the top and west at the bottom, entries and exits on the bottom edge (parking/README.md)");
  o->bays_opt = cmd->add_option("--bays", o->bays, "at least this many bays; picks the free sizes below");
  o->aisles_opt = cmd->add_option("--aisles", o->aisles, "one-way aisles, an even number >= 2");
  o->per_side_opt = cmd->add_option("--bays-per-side", o->bays_per_side, "bays along each side of every aisle");
  cmd->add_option("--block", o->request.block, "at most this many bays in a row between two cross-aisles")
      ->capture_default_str();
  cmd->add_option("--entries", o->request.entries, "entries, below up aisles: 1 .. aisles/2")->capture_default_str();
  cmd->add_option("--exits", o->request.exits, "exits, below down aisles: 1 .. aisles/2")->capture_default_str();
  cmd->add_option("--out", o->out_file, "the afada map file to write")->required();
  cmd->add_option("--sumo", o->sumo_dir, "also write the SUMO network (as `afada net`) into this folder");
  cmd->add_option("--cell-size", o->cell_size_m, "with --sumo: side of a cell in metres")
      ->check(CLI::Range(0.05, 1000.0))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  cmd->callback([o, &exit_code] { exit_code = run_generate(*o); });
}

}  // namespace

void add_parking_command(CLI::App& app, int& exit_code) {
  CLI::App* parking = app.add_subcommand("parking", "Parking lots for the automated-parking application (issue 6)");
  parking->require_subcommand(1);
  add_generate_command(*parking, exit_code);
}

}  // namespace afada
