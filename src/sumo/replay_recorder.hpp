// The replay of a SUMO run: each vehicle's route with a stop at every cell it
// rested on, released at the times the run released it, written as stock SUMO
// files (replay.sumocfg, replay.rou.xml, replay.gui.xml) so that
// `sumo-gui -c replay.sumocfg` replays the run vehicle for vehicle without afada.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/ids.hpp"
#include "sumo/sumo_world_params.hpp"

namespace afada::sumo {

class ReplayRecorder {
 public:
  explicit ReplayRecorder(const SumoWorldParams& params) : params_(params) {}

  // SUMO got vehicle `v` at `t_s`, standing at the end of `edge` (off the lane in a bay).
  void entered(VehicleId v, double t_s, const std::string& edge, bool in_bay);
  // Its stop was released at `t_s` (the SUMO time the resume was sent) for one at
  // the end of the last edge of `drive` (a parking stop: `bay`); it drives through
  // the ones before without stopping.
  void released(VehicleId v, double t_s, const std::vector<std::string>& drive, bool bay);
  void left(VehicleId v, double t_s);
  // SUMO's time at the end: where the replay ends.
  void ended_at(double t_s) { end_s_ = t_s; }

  // The three files' text: routes, configuration (naming the network file), GUI settings.
  std::string routes_xml() const;
  std::string config_xml(const std::string& net_file_name) const;
  static std::string gui_xml();
  // Writes DIR/replay.sumocfg, replay.rou.xml and replay.gui.xml, next to the
  // network (DIR/<net_file_name>). Throws std::runtime_error if a file cannot be written.
  void write(const std::filesystem::path& dir, const std::string& net_file_name) const;

 private:
  // What a replay needs of one vehicle: when SUMO got it, where, and when each
  // stop was released (the SUMO time at which the resume was sent).
  struct Trace {
    double depart_s = 0.0;
    std::vector<std::string> edges;
    std::vector<std::size_t> stop_edges;  // the edges with a stop at their end, in order
    std::vector<double> released_s;  // one per stop but the last
    std::optional<double> left_s;
    std::vector<bool> parking;  // one per stop: a parking stop (in a bay)
  };
  std::string vehicle_xml(std::size_t i) const;

  SumoWorldParams params_;
  std::vector<Trace> traces_;  // by vehicle number
  double end_s_ = 0.0;
};

}  // namespace afada::sumo
