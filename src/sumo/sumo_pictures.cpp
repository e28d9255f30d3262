#include "sumo/sumo_pictures.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "sumo/programs.hpp"

namespace afada::sumo {

namespace {

void require(const char* program, const char* package) {
  if (run_program(fmt::format("command -v {}", program)).first != 0) {
    throw std::runtime_error(
        fmt::format("pictures need {} (Debian package {}): apt-get install -y {}", program, package, package));
  }
}

}  // namespace

Pictures make_pictures(const std::filesystem::path& dir, const ScreenshotOptions& o) {
  if (!(o.every_s > 0.0) || o.to_s < o.from_s) throw std::invalid_argument("make_pictures: bad frame times");
  require("sumo-gui", "sumo");
  require("xvfb-run", "xvfb");
  require("convert", "imagemagick");
  const std::filesystem::path frames = dir / "frames";
  std::filesystem::remove_all(frames);
  std::filesystem::create_directories(frames);
  // The replay's own view settings, plus one snapshot per frame time.
  std::string settings =
      "<viewsettings>\n"
      "    <scheme name=\"real world\"/>\n"
      "    <delay value=\"0\"/>\n";
  std::size_t count = 0;
  for (double t = o.from_s; t <= o.to_s + 1e-9; t = o.from_s + o.every_s * static_cast<double>(count)) {
    settings += fmt::format("    <snapshot file=\"frames/frame_{:05d}.png\" time=\"{:.2f}\"/>\n", count, t);
    ++count;
  }
  settings += "</viewsettings>\n";
  {
    std::ofstream out(dir / "screenshots.gui.xml");
    out << settings;
  }
  const auto [gui_status, gui_output] = run_program(
      fmt::format("cd '{}' && SUMO_HOME='{}' xvfb-run -a -s '-screen 0 {}x{}x24' sumo-gui -c replay.sumocfg "
                  "--gui-settings-file screenshots.gui.xml --window-size {},{} --quit-on-end --start --end {:.2f}",
                  dir.string(), sumo_home(), o.width + 200, o.height + 200, o.width, o.height, o.to_s + 1.0));
  std::size_t made = 0;
  while (made < count && std::filesystem::exists(frames / fmt::format("frame_{:05d}.png", made))) ++made;
  if (gui_status != 0 || made == 0) {
    throw std::runtime_error(
        fmt::format("sumo-gui made {} of {} frames (exit {}):\n{}", made, count, gui_status, gui_output));
  }
  const std::filesystem::path gif = dir / "run.gif";
  const auto [convert_status, convert_output] = run_program(
      fmt::format("cd '{}' && convert -delay {} -loop 0 frames/frame_*.png -resize {}x{} -layers Optimize run.gif",
                  dir.string(), o.frame_delay_cs, o.gif_width, o.gif_width));
  if (convert_status != 0) throw std::runtime_error("convert failed:\n" + convert_output);
  std::filesystem::remove(dir / "screenshots.gui.xml");
  return {made, gif};
}

}  // namespace afada::sumo
