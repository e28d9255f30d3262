#include "sumo/replay_recorder.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace afada::sumo {

void ReplayRecorder::entered(VehicleId v, double t_s, const std::string& edge, bool in_bay) {
  if (traces_.size() <= v.value) traces_.resize(v.value + 1);
  traces_[v.value] = Trace{t_s, {edge}, {0}, {}, std::nullopt, {in_bay}};
}

void ReplayRecorder::released(VehicleId v, double t_s, const std::vector<std::string>& drive, bool bay) {
  Trace& t = traces_.at(v.value);
  t.released_s.push_back(t_s);
  t.edges.insert(t.edges.end(), drive.begin(), drive.end());
  t.stop_edges.push_back(t.edges.size() - 1);
  t.parking.push_back(bay);
}

void ReplayRecorder::left(VehicleId v, double t_s) { traces_.at(v.value).left_s = t_s; }

std::string ReplayRecorder::vehicle_xml(std::size_t i) const {
  const Trace& t = traces_[i];
  const double s = params_.cell_size_m;
  std::string xml = fmt::format(
      R"(    <vehicle id="{}" type="{}" depart="{:.2f}" departLane="0" departPos="{:.2f}" departSpeed="0">)",
      sumo_id(VehicleId{static_cast<std::uint32_t>(i)}), kVehicleType, t.depart_s, s);
  xml += fmt::format("\n        <route edges=\"{}\"/>\n", fmt::join(t.edges, " "));
  for (std::size_t k = 0; k < t.stop_edges.size(); ++k) {
    // A stop released by a resume sent at SUMO time T ends in the step from T
    // on; in a route file that is `until` one step earlier. A parking stop's
    // vehicle takes a step more to get back onto its lane after a resume.
    std::optional<double> until;
    if (k < t.released_s.size()) until = t.released_s[k] - (t.parking[k] ? 0.0 : params_.step_s);
    if (k + 1 == t.stop_edges.size() && t.left_s) until = t.left_s;
    xml += fmt::format(R"(        <stop lane="{}_0" endPos="{:.2f}"{})", t.edges[t.stop_edges[k]], s,
                       t.parking[k] ? R"( parking="true")" : "");
    xml += until ? fmt::format(R"( until="{:.2f}"/>)", std::max(0.0, *until)) : std::string(R"( duration="1e9"/>)");
    xml += "\n";
  }
  return xml + "    </vehicle>\n";
}

std::string ReplayRecorder::routes_xml() const {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < traces_.size(); ++i) {
    if (!traces_[i].edges.empty()) order.push_back(i);
  }
  // SUMO wants vehicles sorted by departure.
  std::stable_sort(order.begin(), order.end(),
                   [this](std::size_t a, std::size_t b) { return traces_[a].depart_s < traces_[b].depart_s; });
  std::string routes = "<!-- afada replay: each vehicle's cells as stops, released when the run released them -->\n";
  routes += "<routes>\n";
  routes += fmt::format(
      R"(    <vType id="{}" length="{:.2f}" minGap="0" maxSpeed="{:.2f}" accel="{:.2f}" decel="{:.2f}" sigma="0" speedDev="0"/>)",
      kVehicleType, params_.length_m, params_.max_speed_mps, params_.accel, params_.decel);
  routes += "\n";
  for (std::size_t i : order) routes += vehicle_xml(i);
  return routes + "</routes>\n";
}

std::string ReplayRecorder::config_xml(const std::string& net_file_name) const {
  return fmt::format(
      "<!-- afada replay: sumo-gui -c replay.sumocfg (no afada code needed) -->\n"
      "<configuration>\n"
      "    <input>\n"
      "        <net-file value=\"{}\"/>\n"
      "        <route-files value=\"replay.rou.xml\"/>\n"
      "        <gui-settings-file value=\"replay.gui.xml\"/>\n"
      "    </input>\n"
      "    <time>\n"
      "        <step-length value=\"{}\"/>\n"
      "        <end value=\"{:.2f}\"/>\n"
      "    </time>\n"
      "    <processing>\n"
      "        <time-to-teleport value=\"-1\"/>\n"
      "        <collision.action value=\"warn\"/>\n"
      "    </processing>\n"
      "    <random_number>\n"
      "        <seed value=\"{}\"/>\n"
      "    </random_number>\n"
      "</configuration>\n",
      net_file_name, params_.step_s, end_s_, sumo_seed(params_.seed));
}

std::string ReplayRecorder::gui_xml() {
  return "<viewsettings>\n"
         "    <scheme name=\"real world\"/>\n"
         "    <delay value=\"100\"/>\n"
         "</viewsettings>\n";
}

void ReplayRecorder::write(const std::filesystem::path& dir, const std::string& net_file_name) const {
  for (const auto& [name, text] : {std::pair<const char*, std::string>{"replay.rou.xml", routes_xml()},
                                   {"replay.sumocfg", config_xml(net_file_name)},
                                   {"replay.gui.xml", gui_xml()}}) {
    std::ofstream out(dir / name, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error(fmt::format("cannot write {}", (dir / name).string()));
  }
}

}  // namespace afada::sumo
