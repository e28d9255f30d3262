#include "app/sumo_worlds.hpp"

#include <fmt/format.h>

#include <memory>

#include "sumo/sumo_backend.hpp"

namespace afada {

namespace {

// A SUMO world for `s`, its files in `dir`.
TrafficRun::WorldFactory sumo_world(Scenario& s, const std::filesystem::path& dir, bool two_threads) {
  sumo::SumoWorldParams params;
  params.two_threads = two_threads;
  return sumo::prepare_sumo(s, dir, false, params);
}

}  // namespace

WorldMaker experiment_world_maker(const std::filesystem::path& dir, bool two_threads) {
  return [dir, two_threads](Scenario& s) { return sumo_world(s, dir, two_threads); };
}

nlohmann::ordered_json sumo_details() {
  const sumo::SumoWorldParams d;
  return {{"client", "libsumo"},
          {"step_s", d.step_s},
          {"vehicle_length_m", "min(3.2, 0.4 x cell_size_m)"},
          {"max_speed_mps", d.max_speed_mps},
          {"accel", d.accel},
          {"decel", d.decel}};
}

parking::CapacityWorldMaker capacity_world_maker(bool two_threads) {
  return [two_threads](Scenario& s, const std::filesystem::path& dir) { return sumo_world(s, dir, two_threads); };
}

parking::CompareWorld compare_world(const std::string& backend_name) {
  parking::CompareWorld w;
  if (backend_name != "sumo") return w;
  w.move_time_s = sumo::move_time_bound_s(sumo::SumoWorldParams{});
  w.make_row = [](Scenario& s, const std::filesystem::path& dir) {
    parking::RowWorld row;
    row.factory = sumo_world(s, dir, /*two_threads=*/true);
    row.collisions = [](const TrafficRun& run) {
      const sumo::SumoWorld* world = sumo::sumo_world(run);
      if (world == nullptr) return std::string();
      return fmt::format(" / {} / {}", world->oracle().overlaps().size(), world->oracle().sumo_collisions());
    };
    return row;
  };
  return w;
}

}  // namespace afada
