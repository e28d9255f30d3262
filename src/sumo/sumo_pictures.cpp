#include "sumo/sumo_pictures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "sumo_files/programs.hpp"

namespace afada::sumo {

namespace {

void require(const char* program, const char* package) {
  if (!find_program(program)) {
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
  // The frames in the order of the shell's frames/frame_*.png, named relative to
  // DIR, where convert runs.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames")) {
    const std::string name = e.path().filename().string();
    if (name.size() >= 10 && name.rfind("frame_", 0) == 0 && name.compare(name.size() - 4, 4, ".png") == 0) {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  // ImageMagick holds every frame in memory and Debian's policy caps that: a long
  // run's animation takes every k-th frame, each shown k times as long.
  const std::size_t every = (names.size() + kMaxAnimationFrames - 1) / kMaxAnimationFrames;
  ChildSpec convert;
  convert.argv = {"convert", "-delay", std::to_string(o.frame_delay_cs * static_cast<int>(every)), "-loop", "0"};
  for (std::size_t k = 0; k < names.size(); k += every) convert.argv.push_back("frames/" + names[k]);
  convert.argv.insert(convert.argv.end(),
                      {"-resize", fmt::format("{}x{}", o.gif_width, o.gif_width), "-layers", "Optimize", "run.gif"});
  convert.cwd = dir;
  convert.out = ChildOutput::Capture;
  convert.err = ChildOutput::ToStdout;
  convert.missing_hint = missing_hint("convert");
  run_checked(convert, kToolTimeLimit);
  return {frames, gif};
}

}  // namespace afada::sumo
