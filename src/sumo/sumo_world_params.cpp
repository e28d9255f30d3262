#include "sumo/sumo_world_params.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "core/rng.hpp"


namespace afada::sumo {

std::vector<std::string> sumo_options(const SumoWorldParams& p) {
  std::vector<std::string> args{"-n",
                                p.net_file.string(),
                                "--step-length",
                                fmt::format("{}", p.step_s),
                                "--seed",
                                fmt::format("{}", sumo_seed(p.seed)),
                                "--collision.action",
                                "warn",
                                "--collision.check-junctions",
                                "true",
                                "--no-warnings",
                                "false"};
  if (p.output_dir) {
    const auto out = [&](const char* name) { return (*p.output_dir / name).string(); };
    if (p.fcd_period_s > 0.0) {  // the summary, too, walks every vehicle at every step it writes
      const std::string period = fmt::format("{}", p.fcd_period_s);
      args.insert(args.end(), {"--device.fcd.period", period, "--summary-output.period", period});
    }
    args.insert(args.end(), {"--fcd-output", out("fcd.xml"), "--tripinfo-output", out("tripinfo.xml"),
                             "--tripinfo-output.write-unfinished", "true", "--summary-output", out("summary.xml"),
                             "--statistic-output", out("statistics.xml"), "--collision-output", out("collisions.xml")});
  }
  return args;
}

int sumo_seed(std::uint64_t master) {
  return static_cast<int>(derive_seed(master, StreamPurpose::Sumo) % 2147483648ULL);
}

double move_time_bound_s(const SumoWorldParams& p) {
  const double s = p.cell_size_m, v = p.max_speed_mps, a = p.accel, b = p.decel;
  // Rest to rest over s: triangular if v is never reached, else trapezoidal.
  const double ramps = v * v / (2 * a) + v * v / (2 * b);
  const double t = s < ramps ? std::sqrt(2 * s * (a + b) / (a * b)) : s / v + v / (2 * a) + v / (2 * b);
  return 1.25 * t + 2 * p.step_s;
}

bool reads_less_than_an_edge_apart(const SumoWorldParams& p) { return p.max_speed_mps * p.step_s < p.length_m; }

std::string sumo_id(VehicleId v) { return fmt::format("v{}", v.value); }

std::optional<VehicleId> vehicle_of(const std::string& id) {
  std::uint32_t i = 0;
  const char* end = id.data() + id.size();
  if (id.size() < 2 || id[0] != 'v' || std::from_chars(id.data() + 1, end, i).ptr != end) return std::nullopt;
  return VehicleId{i};
}

}  // namespace afada::sumo
