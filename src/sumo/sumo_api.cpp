#include "sumo/sumo_api.hpp"

namespace afada::sumo {

std::unique_ptr<SumoApi> make_libsumo_api();  // sumo_api_libsumo.cpp
std::unique_ptr<SumoApi> make_traci_api();    // sumo_api_traci.cpp

const char* to_string(Client c) { return c == Client::Libsumo ? "libsumo" : "libtraci"; }

std::unique_ptr<SumoApi> make_api(Client client) {
  return client == Client::Libsumo ? make_libsumo_api() : make_traci_api();
}

}  // namespace afada::sumo
