#include "parking/lot_demand.hpp"

#include <fmt/format.h>

#include "core/input_error.hpp"

namespace afada::parking {

LotDemand make_lot_demand(const DemandRequest& r, const GridMap& map) {
  DemandDef def;
  def.rate_per_h = r.rate_per_h;
  def.duration_s = r.hours * 3600.0;
  def.dwell = parse_dwell(r.dwell, "command line: --dwell");
  def.entry_choice = parse_entry_choice(r.entry_choice, "command line: --entry-choice");
  def.exit_choice = parse_exit_choice(r.exit_choice, "command line: --exit-choice");
  def.seed = r.seed;
  LotDemand d;
  d.ports = lot_ports(map, r.lot_file);
  const std::string common = fmt::format("dwell {}, entries {}, exits {}, seed {}", dwell_text(def.dwell),
                                         to_string(def.entry_choice), to_string(def.exit_choice), def.seed);
  if (!r.routes_file.empty()) {
    d.arrivals = read_route_file(r.routes_file, def, d.ports);
    d.end_s = d.arrivals.back().t_s;
    d.description = fmt::format("route file {} ({} where it says nothing)", r.routes_file, common);
    return d;
  }
  if (!r.rate_given) throw InputError("command line", 0, "--rate: required (or give --routes FILE)");
  check_demand_def(def);
  d.arrivals = poisson_arrivals(def, d.ports);
  d.end_s = def.duration_s;
  d.description = fmt::format("Poisson {}/h for {} h, {}", def.rate_per_h, r.hours, common);
  return d;
}

}  // namespace afada::parking
