#include "sumo/sumo_pictures.hpp"

#include <fmt/format.h>

#include <cstdlib>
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

Rgba cell_colour(CellState s) {
  switch (s) {
    case CellState::Absent: return {0, 0, 0, 0};
    case CellState::Free: return {200, 200, 200, 255};       // light grey
    case CellState::VacantBay: return {150, 210, 150, 255};  // light green
    case CellState::Reserved: return {250, 190, 40, 255};    // amber
    case CellState::Occupied: return {60, 130, 230, 255};    // blue
    case CellState::Failed: return {220, 40, 40, 255};       // red
  }
  return {0, 0, 0, 0};
}

SessionOptions gui_session(bool headless, const PictureOptions& o) {
  require("sumo-gui", "sumo");
  SessionOptions s;
  s.client = Client::Traci;
  s.program = "sumo-gui";
  s.extra_args = {"--start", "--quit-on-end", "--delay",
                  "0",       "--window-size", fmt::format("{},{}", o.width + 40, o.height + 120)};
  if (headless) {
    require("xvfb-run", "xvfb");
    s.launcher = {"xvfb-run", "-a", "-s", fmt::format("-screen 0 {}x{}x24", o.width + 240, o.height + 320)};
  } else {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') {
      throw std::runtime_error("--gui needs a display (DISPLAY is not set); --screenshots takes pictures without one");
    }
  }
  return s;
}

Pictures make_animation(const std::filesystem::path& dir, const PictureOptions& o) {
  require("convert", "imagemagick");
  std::size_t frames = 0;
  while (std::filesystem::exists(dir / "frames" / fmt::format("frame_{:05d}.png", frames))) ++frames;
  if (frames == 0) throw std::runtime_error(fmt::format("no frames in {}", (dir / "frames").string()));
  const std::filesystem::path gif = dir / "run.gif";
  const auto [status, output] = run_program(
      fmt::format("cd '{}' && convert -delay {} -loop 0 frames/frame_*.png -resize {}x{} -layers Optimize run.gif",
                  dir.string(), o.frame_delay_cs, o.gif_width, o.gif_width));
  if (status != 0) throw std::runtime_error("convert failed:\n" + output);
  return {frames, gif};
}

}  // namespace afada::sumo
