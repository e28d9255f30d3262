// The parking part of a scenario: the `parking:` section read into a lot's demand,
// and the demand's arrivals made into vehicles (sim/scenario.hpp, sim/demand.hpp).
#include <utility>
#include <vector>

#include "sim/demand.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_reader.hpp"

namespace afada {

// The lot's vehicles from its demand: each waits outside its entry from its
// arrival time, looks for a bay with the cells, dwells, and leaves by its exit.
void read_parking(const YamlReader& r, const YAML::Node& n, Scenario& s, const std::filesystem::path& base) {
  r.check_keys(n, "parking", {"search", "rate_per_h", "duration_s", "dwell", "entry_choice", "exit_choice", "routes"});
  Scenario::Parking p;
  p.demand.seed = s.seed;
  if (const YAML::Node k = n["search"]) {
    p.search = r.choice<BaySearch>(k, "search", {{"greedy", BaySearch::Greedy}, {"gradient", BaySearch::Gradient}});
  }
  r.number_into(n, "rate_per_h", p.demand.rate_per_h, 1e-6, 1e7);
  r.number_into(n, "duration_s", p.demand.duration_s, 0.001, 1e9);
  const auto parked = [&r](const YAML::Node& node, const char* key, auto parse) {
    try {
      return parse(r.text(node, key), key);
    } catch (const InputError& e) {
      r.fail(node, e.what());
    }
  };
  if (const YAML::Node d = n["dwell"]) p.demand.dwell = parked(d, "dwell", parking::parse_dwell);
  if (const YAML::Node e = n["entry_choice"])
    p.demand.entry_choice = parked(e, "entry_choice", parking::parse_entry_choice);
  if (const YAML::Node e = n["exit_choice"]) {
    if (e.IsScalar() && e.as<std::string>() == "any") {
      p.any_exit = true;
    } else {
      p.demand.exit_choice = parked(e, "exit_choice", parking::parse_exit_choice);
    }
  }
  const parking::LotPorts ports = parking::lot_ports(s.map, s.map_file.string());
  std::vector<parking::Arrival> arrivals;
  if (const YAML::Node f = n["routes"]) {
    p.routes = base / r.text(f, "routes");
    arrivals = parking::read_route_file(p.routes, p.demand, ports);
  } else {
    arrivals = parking::poisson_arrivals(p.demand, ports);
  }
  for (VehicleSpec& v : parking_vehicles(p, ports, arrivals, n.Mark().line + 1)) s.vehicles.push_back(std::move(v));
  s.parking = p;
}

std::vector<VehicleSpec> parking_vehicles(const Scenario::Parking& p, const parking::LotPorts& ports,
                                          const std::vector<parking::Arrival>& arrivals, int line) {
  std::vector<VehicleSpec> out;
  for (const parking::Arrival& a : arrivals) {
    VehicleSpec v;
    v.name = a.id;
    v.start = ports.entries[static_cast<std::size_t>(a.entry)];
    // Its exit, or with exit_choice `any` the one the cells find nearest to its bay.
    if (p.any_exit) {
      v.destinations = ports.exits;
      v.any_one = true;
    } else {
      v.destinations = {ports.exits[static_cast<std::size_t>(a.exit)]};
    }
    v.enter_s = a.t_s;
    v.from_outside = true;
    v.leave_at_end = true;
    v.dwell_s = a.dwell_s;
    v.park = p.search;
    v.line = line;
    out.push_back(v);
  }
  return out;
}

}  // namespace afada
