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
    const bool reached = std::any_of(kDirections.begin(), kDirections.end(),
                                     [&](Direction d) { return cells.can_move(step(v.start, d), opposite(d)); });
    if (!reached) {
      throw InputError(scenario.source, v.line,
                       fmt::format("vehicle {}: start {}: no move leads into this cell, so SUMO has no lane to place "
                                   "the car on (the grid backend can: --backend grid)",
                                   v.name, to_string(v.start)));
    }
  }
}

TrafficRun::WorldFactory prepare_sumo(Scenario& scenario, const std::filesystem::path& dir, bool outputs,
                                      const std::shared_ptr<SumoBackend>& backend) {
  NetworkOptions net;
  net.cell_size_m = scenario.cell_size_m;
  SumoWorldParams& p = backend->params;
  p.added_cells = added_cells(scenario);
  const NetworkFiles files = write_network(NetworkCells(scenario.map, p.added_cells), net, dir, "network");
  p.net_file = files.net;
  p.cell_size_m = scenario.cell_size_m;
  p.step_s = scenario.sumo_step_s;
  p.length_m = std::min(p.length_m, 0.4 * scenario.cell_size_m);  // at rest within its half of the cell
  if (outputs) p.output_dir = dir;
  // The cells and vehicles must assume SUMO's longest move, not the grid's.
  scenario.backend = "sumo";
  scenario.network.reservation.timing.move_time_max_s = move_time_bound_s(p);
  scenario.vehicle.timing = scenario.network.reservation.timing;
  return [backend](EventQueue& /*queue*/, const Scenario& s) {
    auto world = std::make_unique<SumoWorld>(s.map, backend->params);
    backend->world = world.get();
    return world;
  };
}

CellState cell_state(const CellNetwork& network, Position p) {
  const CellId id = network.map().id_of(p);
  if (!network.is_present(id)) return CellState::Absent;
  if (network.is_crashed(id)) return CellState::Failed;
  if (network.floor_covered(id)) return CellState::Occupied;
  if (network.cell(id)->reserved_for()) return CellState::Reserved;
  if (network.map().at(p).kind == CellKind::Bay) return CellState::VacantBay;
  return CellState::Free;
}

void show_cells(const SumoBackend& backend, const CellNetwork& network) {
  backend.world->paint_cells([&network](Position p) { return cell_colour(cell_state(network, p)); });
}

nlohmann::ordered_json backend_report(const SumoBackend& backend, double warmup_s) {
  const SumoWorld& w = *backend.world;
  nlohmann::ordered_json overlaps = nlohmann::ordered_json::array();
  for (const auto& e : w.overlaps()) {
    if (overlaps.size() >= 100) break;  // the first 100 tell the story
    overlaps.push_back({{"t_s", e.t_s - warmup_s}, {"cell", {e.cell.x, e.cell.y}}, {"vehicles", {e.first, e.second}}});
  }
  return {{"name", "sumo"},
          {"client", to_string(backend.params.session.client)},
          {"program", backend.params.session.client == Client::Libsumo ? "sumo" : backend.params.session.program},
          {"step_s", backend.params.step_s},
          {"vehicle_length_m", backend.params.length_m},
          {"max_speed_mps", backend.params.max_speed_mps},
          {"move_time_bound_s", move_time_bound_s(backend.params)},
          {"steps", w.steps()},
          {"routes_set", w.routes_set()},
          {"collisions_our_oracle", w.overlaps().size()},
          {"collisions_sumo", w.sumo_collisions()},
          {"overlaps", overlaps},
          {"sumo_errors", w.error_messages()},
          {"vanished", w.vanished()},
          {"vehicle_steps", w.vehicle_steps()}};
}

nlohmann::ordered_json backend_wall_report(const SumoBackend& backend, double wall_s) {
  const SumoWorld& w = *backend.world;
  const double scenario_s = w.wall_since_scenario_s();
  return {{"threads", backend.params.two_threads ? 2 : 1},
          {"in_sumo_step_s", w.wall_in_step_s()},
          {"events_beside_sumo_step_s", w.wall_beside_step_s()},
          {"vehicle_steps_per_s", static_cast<double>(w.vehicle_steps()) / wall_s},
          {"share_outside_sumo_step", 1.0 - w.wall_in_step_s() / wall_s},
          {"outside_sumo_step_s",
           {{"events", w.outside_step().events_s},
            {"waiting_for_events", w.outside_step().waiting_s},
            {"sumo_commands", w.outside_step().sumo_commands_s},
            {"oracle", w.outside_step().oracle_s},
            {"arrivals_and_pictures", w.outside_step().arrivals_s}}},
          {"after_warmup_s", scenario_s},
          {"share_outside_sumo_step_after_warmup",
           scenario_s > 0.0 ? 1.0 - w.wall_in_step_since_scenario_s() / scenario_s : 0.0}};
}

std::string backend_summary(const SumoBackend& backend) {
  const SumoWorld& w = *backend.world;
  return fmt::format("  SUMO: our footprint oracle {} collisions, SUMO's {}; {} SUMO errors, {} vanished\n",
                     w.overlaps().size(), w.sumo_collisions(), w.sumo_errors(), w.vanished());
}

}  // namespace afada::sumo
