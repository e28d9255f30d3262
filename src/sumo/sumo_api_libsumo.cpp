// SumoApi through libsumo: SUMO runs in this process (one simulation at a time).
#include <libsumo/libsumo.h>

#include <stdexcept>

#include "sumo/sumo_api_calls.hpp"

namespace afada::sumo {

namespace {

struct Libsumo {
  using Simulation = libsumo::Simulation;
  using Vehicle = libsumo::Vehicle;
  using VehicleType = libsumo::VehicleType;
  using Route = libsumo::Route;
  using Polygon = libsumo::Polygon;
  using GUI = libsumo::GUI;
};

class LibsumoApi final : public ApiCalls<Libsumo> {
 public:
  Client client() const override { return Client::Libsumo; }
  void start(const std::vector<std::string>& cmd) override {
    try {
      libsumo::Simulation::start(cmd);
    } catch (const std::exception& e) {
      throw std::runtime_error(e.what());
    }
  }
  void close() override { libsumo::Simulation::close(); }
};

}  // namespace

std::unique_ptr<SumoApi> make_libsumo_api() { return std::make_unique<LibsumoApi>(); }

}  // namespace afada::sumo
