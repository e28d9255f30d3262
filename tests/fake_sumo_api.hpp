// A SumoApi without SUMO, for the SUMO world's parts in tests: vehicles' places
// are set by the test (road, lane position, stop end), what is drawn and shot is
// recorded, and any other call fails the test.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sumo/sumo_api.hpp"

namespace afada::testing {

class FakeSumoApi final : public sumo::SumoApi {
 public:
  struct Place {
    std::string road;
    std::optional<double> lane_position_m;  // none: parked off the lane
    std::optional<double> stop_end_m;
  };
  std::map<std::string, Place> places;
  std::vector<std::string> colliding_now;  // both vehicles of each collision
  double time_s = 0.0;
  std::map<std::string, sumo::Rgba> polygons;
  std::vector<std::string> screenshots;
  std::vector<std::string> asked_road;  // the ids road() was asked for, in order
  bool refuse_screenshots = false;

  sumo::Client client() const override { return sumo::Client::Libsumo; }
  void start(const std::vector<std::string>&) override { unused("start"); }
  void close() override { unused("close"); }
  void step() override { unused("step"); }
  double time() override { return time_s; }
  std::pair<int, std::string> version() override { return {0, "fake"}; }
  void add_type(const sumo::VehicleTypeSpec&) override { unused("add_type"); }
  void add_route(const std::string&, const std::vector<std::string>&) override { unused("add_route"); }
  void add_vehicle(const std::string&, const std::string&, const std::string&, double) override {
    unused("add_vehicle");
  }
  void set_stop(const std::string&, const std::string&, double, bool) override { unused("set_stop"); }
  int stop_state(const std::string&) override {
    unused("stop_state");
    return 0;
  }
  std::optional<double> stop_end(const std::string& id) override { return place(id).stop_end_m; }
  void set_route_id(const std::string&, const std::string&) override { unused("set_route_id"); }
  void resume(const std::string&) override { unused("resume"); }
  void remove(const std::string&) override { unused("remove"); }
  std::string road(const std::string& id) override {
    asked_road.push_back(id);
    return place(id).road;
  }
  std::optional<double> lane_position(const std::string& id) override { return place(id).lane_position_m; }
  std::vector<std::string> colliding() override { return colliding_now; }
  std::vector<std::string> arrived() override { return none("arrived"); }
  std::vector<std::string> departed() override { return none("departed"); }
  std::vector<std::string> stops_started() override { return none("stops_started"); }
  std::vector<std::string> stops_ended() override { return none("stops_ended"); }
  void add_polygon(const std::string& id, const std::vector<std::pair<double, double>>&, sumo::Rgba colour,
                   int) override {
    polygons[id] = colour;
  }
  void set_polygon_colour(const std::string& id, sumo::Rgba colour) override { polygons.at(id) = colour; }
  void screenshot(const std::string& file, int, int) override {
    if (refuse_screenshots) throw std::runtime_error("no view");
    screenshots.push_back(file);
  }
  void set_scheme(const std::string&) override {}

 private:
  const Place& place(const std::string& id) const {
    const auto it = places.find(id);
    if (it == places.end()) throw std::runtime_error("no vehicle " + id);
    return it->second;
  }
  static std::vector<std::string> none(const char* what) {
    unused(what);
    return {};
  }
  static void unused(const char* what) { ADD_FAILURE() << "FakeSumoApi::" << what << " is not expected here"; }
};

}  // namespace afada::testing
