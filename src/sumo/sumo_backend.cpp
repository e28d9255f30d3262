#include "sumo/sumo_backend.hpp"

#include "sumo/sumo_network.hpp"

namespace afada::sumo {

TrafficRun::WorldFactory prepare_sumo(Scenario& scenario, const std::filesystem::path& dir, bool outputs,
                                      const std::shared_ptr<SumoBackend>& backend) {
  NetworkOptions net;
  net.cell_size_m = scenario.cell_size_m;
  SumoWorldParams& p = backend->params;
  for (const ScriptedEvent& e : scenario.events) {
    if (e.kind == ScriptedEvent::Kind::Add) p.added_cells.insert(e.cell);
  }
  const NetworkFiles files = write_network(NetworkCells(scenario.map, p.added_cells), net, dir, "network");
  p.net_file = files.net;
  p.cell_size_m = scenario.cell_size_m;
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

}  // namespace afada::sumo
