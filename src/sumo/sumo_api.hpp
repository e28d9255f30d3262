// The part of SUMO's API that afada uses, behind one interface with two clients
// (docs/sumo-backend.md, "libsumo or libtraci"): libsumo runs SUMO inside this process (fast; no GUI), libtraci
// talks to a separate `sumo` or `sumo-gui` over a TraCI socket (to watch a run
// live, or to take pictures with cells coloured). libsumo and libtraci share their
// header files and differ only in namespace, so each client is compiled in a
// translation unit of its own (sumo_api_libsumo.cpp, sumo_api_traci.cpp) from the
// one implementation in sumo_api_calls.hpp; the code that drives vehicles is the
// same for both.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace afada::sumo {

enum class Client { Libsumo, Traci };
const char* to_string(Client c);

using Rgba = std::array<unsigned char, 4>;

struct VehicleTypeSpec {
  std::string id;
  double length_m = 0.0;
  double min_gap_m = 0.0;
  double max_speed_mps = 0.0;
  double accel = 0.0;
  double decel = 0.0;
  double speed_dev = 0.0;
  double sigma = 0.5;  // Krauss driver imperfection (SUMO's default 0.5; 0: no dawdling)
};

class SumoApi {
 public:
  virtual ~SumoApi() = default;
  virtual Client client() const = 0;

  // `cmd` is a whole command line, program first ("sumo" or "sumo-gui"; with
  // libtraci also a launcher such as "xvfb-run -a sumo-gui"). libsumo ignores the
  // program and runs SUMO in process. Throws SUMO's error as std::runtime_error.
  virtual void start(const std::vector<std::string>& cmd) = 0;
  virtual void close() = 0;
  virtual void step() = 0;
  virtual double time() = 0;
  virtual std::pair<int, std::string> version() = 0;

  virtual void add_type(const VehicleTypeSpec& spec) = 0;  // a copy of DEFAULT_VEHTYPE
  virtual void add_route(const std::string& id, const std::vector<std::string>& edges) = 0;
  // Inserted now, at rest at `pos_m` on the route's first edge.
  virtual void add_vehicle(const std::string& id, const std::string& route, const std::string& type, double pos_m) = 0;
  // A stop at pos_m on the edge's lane, until resumed; `parking`: off the lane (SUMO's
  // parking stop), as in a parking bay.
  virtual void set_stop(const std::string& id, const std::string& edge, double pos_m, bool parking) = 0;
  virtual int stop_state(const std::string& id) = 0;                  // bit 0: stopped, bit 1: parking (off the lane)
  virtual std::optional<double> stop_end(const std::string& id) = 0;  // where its next (or current) stop ends
  // The vehicle now follows `route`, one added with add_route (SUMO builds nothing:
  // cheaper than setting the edges themselves).
  virtual void set_route_id(const std::string& id, const std::string& route) = 0;
  virtual void resume(const std::string& id) = 0;
  virtual void remove(const std::string& id) = 0;
  virtual std::string road(const std::string& id) = 0;
  virtual std::optional<double> lane_position(const std::string& id) = 0;  // none: off the lane (parked)
  virtual std::vector<std::string> colliding() = 0;                        // both vehicles of each collision
  virtual std::vector<std::string> arrived() = 0;
  // Vehicles inserted, that began a stop, that ended one, in the last step.
  virtual std::vector<std::string> departed() = 0;
  virtual std::vector<std::string> stops_started() = 0;
  virtual std::vector<std::string> stops_ended() = 0;

  // Filled polygons (the cells in pictures) and screenshots of sumo-gui's view.
  virtual void add_polygon(const std::string& id, const std::vector<std::pair<double, double>>& shape, Rgba colour,
                           int layer) = 0;
  virtual void set_polygon_colour(const std::string& id, Rgba colour) = 0;
  virtual void screenshot(const std::string& file, int width, int height) = 0;
  virtual void set_scheme(const std::string& scheme) = 0;  // sumo-gui's colour scheme, e.g. "real world"
};

std::unique_ptr<SumoApi> make_api(Client client);

}  // namespace afada::sumo
