// SUMO networks from afada and movingai maps: every cell is a
// junction at its centre, every allowed move between neighbours a one-lane edge
// whose length is the cell size, one-way cells give one-way edges and bays are
// dead ends that can be left again. Written as plain XML (.nod.xml, .edg.xml) and
// built into a .net.xml by SUMO's own netconvert (README.md, "afada net"), with turnarounds
// everywhere (by default netconvert leaves them out at "geometry-like" junctions,
// where a robot or a car leaving a bay must turn round too): every edge into a
// junction connects to every edge out of it. This part needs the netconvert
// program, not libsumo.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/grid_map.hpp"

namespace afada::sumo {

struct NetworkOptions {
  double cell_size_m = 8.0;   // a car-sized cell; the paper's robots used 0.16 m
  double lane_width_m = 1.0;  // narrow, so lanes of a two-way pair do not overlap visibly
  double speed_mps = 13.89;   // the edges' speed limit; the vehicle type sets the real speed
};

// SUMO ids: the junction of cell (x,y) is "c<x>_<y>", the edge of the move from a
// to b is "<junction a>-<junction b>". Net coordinates: x * s, (height - 1 - y) * s,
// so north is up as in the map.
std::string junction_id(Position p);
std::string edge_id(Position from, Position to);
// The cells of an edge id as edge_id writes it for cells on a map (coordinates of
// 0 or more), from the text alone; nullopt for any other id (an internal edge's
// ":c1_2_0", "c01_2-c1_3", a cell off the map's "c-1_0", ...).
std::optional<std::pair<Position, Position>> parse_edge_id(std::string_view id);

// The cells a network is built for: the map's, plus cells that scripted events
// add at run time (SUMO's network is fixed, so they must be in it from the start;
// they take GridMap::spec_for_added_cell).
class NetworkCells {
 public:
  // Implicit from a map: a network of just the map's cells.
  NetworkCells(const GridMap& map, std::set<Position> added = {})  // NOLINT(google-explicit-constructor)
      : map_(map), added_(std::move(added)) {}
  const GridMap& map() const { return map_; }
  bool has(Position p) const { return map_.has_cell(p) || added_.count(p) > 0; }
  // Whether the move from `p` in direction `d` is allowed (both cells there).
  bool can_move(Position p, Direction d) const;

 private:
  const GridMap& map_;
  std::set<Position> added_;
};

// InputError naming `source` unless some two cells have a move between them:
// netconvert builds no network without an edge (one cell alone, cells that do not
// touch, or bays only, which never lead to bays).
void check_network_cells(const NetworkCells& cells, const std::string& source);

// Plain XML for netconvert.
std::string nodes_xml(const NetworkCells& cells, const NetworkOptions& options);
std::string edges_xml(const NetworkCells& cells, const NetworkOptions& options);

struct NetworkFiles {
  std::filesystem::path nodes, edges, net;
};

// Writes DIR/<stem>.nod.xml, .edg.xml and .net.xml (netconvert run with the
// options README.md's "afada net" lists). Throws InputError (check_network_cells, before anything
// is written) or std::runtime_error with netconvert's output if it fails or warns;
// nothing of a failed build is left behind.
NetworkFiles write_network(const NetworkCells& cells, const NetworkOptions& options, const std::filesystem::path& dir,
                           const std::string& stem);

// netconvert's arguments (program first) for FILES, named without their folder:
// it runs in their folder.
std::vector<std::string> netconvert_args(const NetworkFiles& files);

// The same joined by spaces, to print (for the README and reproducibility); it is
// never run.
std::string netconvert_command(const NetworkFiles& files);

// Runs netconvert on FILES (nodes and edges written, all in the folder `dir`) to
// write files.net. Throws ChildError (core/child_process.hpp) naming netconvert if
// it is missing or fails, std::runtime_error with its output if it warns.
void run_netconvert(const NetworkFiles& files, const std::filesystem::path& dir);

}  // namespace afada::sumo
