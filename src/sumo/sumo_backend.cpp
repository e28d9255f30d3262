#include "sumo/sumo_backend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "core/input_error.hpp"
#include "sumo/sumo_pictures.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada::sumo {

namespace {
std::set<Position> added_cells(const Scenario& s) {
  std::set<Position> added;
  for (const ScriptedEvent& e : s.events) {
    if (e.kind == ScriptedEvent::Kind::Add) added.insert(e.cell);
  }
  return added;
}
}  // namespace

void check_sumo_network(const Scenario& scenario) {
  const NetworkCells cells(scenario.map, added_cells(scenario));
  check_network_cells(cells, scenario.map_file.string());
  // SUMO places a car at the end of an edge into its start (SumoWorld::enter): a
  // start no move leads into (every neighbour blocked, or one-way away from it) has
  // no lane to stand on.
  for (const VehicleSpec& v : scenario.vehicles) {
    if (!cells.edge_into(v.start)) {
      throw InputError(scenario.source, v.line,
                       fmt::format("vehicle {}: start {}: no move leads into this cell, so SUMO has no lane to place "
                                   "the car on (the grid backend can: --backend grid)",
                                   v.name, to_string(v.start)));
    }
  }
}

TrafficRun::WorldFactory prepare_sumo(Scenario& scenario, const std::filesystem::path& dir, bool outputs,
                                      SumoWorldParams p) {
  NetworkOptions net;
  net.cell_size_m = scenario.cell_size_m;
  p.added_cells = added_cells(scenario);
  const NetworkFiles files = write_network(NetworkCells(scenario.map, p.added_cells), net, dir, "network");
  p.net_file = files.net;
  p.cell_size_m = scenario.cell_size_m;
  p.step_s = scenario.sumo_step_s;
  p.seed = scenario.seed;
  p.length_m = std::min(p.length_m, 0.4 * scenario.cell_size_m);  // at rest within its half of the cell
  if (outputs) p.output_dir = dir;
  scenario.backend = Backend::Sumo;
  set_world_move_time_bound(scenario, move_time_bound_s(p));  // the cells and vehicles assume SUMO's longest move
  return [p](EventQueue& /*queue*/, const Scenario& s) { return std::make_unique<SumoWorld>(s.map, p); };
}

SumoWorld* sumo_world(TrafficRun& run) { return dynamic_cast<SumoWorld*>(&run.world()); }
const SumoWorld* sumo_world(const TrafficRun& run) { return dynamic_cast<const SumoWorld*>(&run.world()); }

CellState cell_state(const CellNetwork& network, Position p) {
  const CellId id = network.map().id_of(p);
  if (!network.is_present(id)) return CellState::Absent;
  if (network.is_crashed(id)) return CellState::Failed;
  if (network.floor_covered(id)) return CellState::Occupied;
  if (network.cell(id)->reserved_for()) return CellState::Reserved;
  if (network.map().at(p).kind == CellKind::Bay) return CellState::VacantBay;
  return CellState::Free;
}

void show_cells(SumoWorld& world, const CellNetwork& network) {
  world.view().paint_cells([&network](Position p) { return cell_colour(cell_state(network, p)); });
}

nlohmann::ordered_json backend_report(const SumoWorld& w, double warmup_s) {
  const SumoWorldParams& p = w.params();
  nlohmann::ordered_json overlaps = nlohmann::ordered_json::array();
  for (const auto& e : w.oracle().overlaps()) {
    if (overlaps.size() >= 100) break;  // the first 100 tell the story
    overlaps.push_back({{"t_s", e.t_s - warmup_s}, {"cell", {e.cell.x, e.cell.y}}, {"vehicles", {e.first, e.second}}});
  }
  return {{"name", "sumo"},
          {"client", to_string(p.session.client)},
          {"program", p.session.client == Client::Libsumo ? "sumo" : p.session.program},
          {"step_s", p.step_s},
          {"vehicle_length_m", p.length_m},
          {"max_speed_mps", p.max_speed_mps},
          {"move_time_bound_s", w.move_time_bound_s()},
          {"steps", w.steps()},
          {"routes_set", w.routes_set()},
          {"collisions_our_oracle", w.oracle().overlaps().size()},
          {"collisions_sumo", w.oracle().sumo_collisions()},
          {"overlaps", overlaps},
          {"sumo_errors", w.error_messages()},
          {"vanished", w.vanished()},
          {"vehicle_steps", w.vehicle_steps()}};
}

std::string backend_summary(const SumoWorld& w) {
  return fmt::format("  SUMO: our footprint oracle {} collisions, SUMO's {}; {} SUMO errors, {} vanished\n",
                     w.oracle().overlaps().size(), w.oracle().sumo_collisions(), w.sumo_errors(), w.vanished());
}

}  // namespace afada::sumo
