// The one implementation of SumoApi's calls, for either client: `Ns` names the
// client's classes (libsumo::Vehicle or libtraci::Vehicle, ...). Included only by
// sumo_api_libsumo.cpp and sumo_api_traci.cpp, after the client's header.
#pragma once

#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

#include "sumo/sumo_api.hpp"

namespace afada::sumo {

template <class Ns>
class ApiCalls : public SumoApi {
 public:
  void step() override { Ns::Simulation::step(); }
  double time() override { return Ns::Simulation::getTime(); }
  std::pair<int, std::string> version() override { return Ns::Simulation::getVersion(); }

  void add_type(const VehicleTypeSpec& s) override {
    Ns::VehicleType::copy("DEFAULT_VEHTYPE", s.id);
    Ns::VehicleType::setLength(s.id, s.length_m);
    Ns::VehicleType::setMinGap(s.id, s.min_gap_m);
    Ns::VehicleType::setMaxSpeed(s.id, s.max_speed_mps);
    Ns::VehicleType::setAccel(s.id, s.accel);
    Ns::VehicleType::setDecel(s.id, s.decel);
    Ns::VehicleType::setSpeedDeviation(s.id, s.speed_dev);
    Ns::VehicleType::setImperfection(s.id, s.sigma);
  }
  void add_route(const std::string& id, const std::vector<std::string>& edges) override { Ns::Route::add(id, edges); }
  void add_vehicle(const std::string& id, const std::string& route, const std::string& type, double pos_m) override {
    Ns::Vehicle::add(id, route, type, "now", "0", fmt::format("{:.2f}", pos_m), "0");
  }
  void set_stop(const std::string& id, const std::string& edge, double pos_m, bool parking) override {
    Ns::Vehicle::setStop(id, edge, pos_m, 0, libsumo::INVALID_DOUBLE_VALUE,
                         parking ? libsumo::STOP_PARKING : libsumo::STOP_DEFAULT);
  }
  int stop_state(const std::string& id) override { return Ns::Vehicle::getStopState(id); }
  std::optional<double> stop_end(const std::string& id) override {
    const auto stops = Ns::Vehicle::getStops(id, 1);
    if (stops.empty() || stops.front().endPos == libsumo::INVALID_DOUBLE_VALUE) return std::nullopt;
    return stops.front().endPos;
  }
  void set_route_id(const std::string& id, const std::string& route) override { Ns::Vehicle::setRouteID(id, route); }
  void resume(const std::string& id) override { Ns::Vehicle::resume(id); }
  void remove(const std::string& id) override { Ns::Vehicle::remove(id); }
  std::string road(const std::string& id) override { return Ns::Vehicle::getRoadID(id); }
  std::optional<double> lane_position(const std::string& id) override {
    const double p = Ns::Vehicle::getLanePosition(id);
    return p == libsumo::INVALID_DOUBLE_VALUE ? std::nullopt : std::optional<double>(p);
  }
  std::vector<std::string> colliding() override { return Ns::Simulation::getCollidingVehiclesIDList(); }
  std::vector<std::string> arrived() override { return Ns::Simulation::getArrivedIDList(); }
  std::vector<std::string> departed() override { return Ns::Simulation::getDepartedIDList(); }
  std::vector<std::string> stops_started() override { return Ns::Simulation::getStopStartingVehiclesIDList(); }
  std::vector<std::string> stops_ended() override { return Ns::Simulation::getStopEndingVehiclesIDList(); }

  void add_polygon(const std::string& id, const std::vector<std::pair<double, double>>& shape, Rgba c,
                   int layer) override {
    libsumo::TraCIPositionVector points;
    for (const auto& [x, y] : shape) {
      libsumo::TraCIPosition p;
      p.x = x;
      p.y = y;
      points.value.push_back(p);
    }
    Ns::Polygon::add(id, points, colour(c), true, "afada-cell", layer);
  }
  void set_polygon_colour(const std::string& id, Rgba c) override { Ns::Polygon::setColor(id, colour(c)); }
  void screenshot(const std::string& file, int width, int height) override {
    Ns::GUI::screenshot("View #0", file, width, height);
  }
  void set_scheme(const std::string& scheme) override { Ns::GUI::setSchema("View #0", scheme); }

 private:
  static libsumo::TraCIColor colour(Rgba c) { return libsumo::TraCIColor(c[0], c[1], c[2], c[3]); }
};

}  // namespace afada::sumo
