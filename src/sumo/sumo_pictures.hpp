// Pictures of a SUMO run. The run itself drives a sumo-gui through
// libtraci (headless under xvfb-run for frames, or on the user's display for
// --gui), with every cell drawn as a square coloured by its state; sumo-gui saves a
// PNG every few simulated seconds and ImageMagick's convert makes the frames an
// animated GIF. Only Debian's programs (sumo-gui, xvfb-run, convert) are needed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sumo/sumo_api.hpp"
#include "sumo/sumo_session.hpp"

namespace afada::sumo {

// The cell colours of the pictures (docs/sumo-backend.md, "Pictures"): a vacant bay is told
// apart from a free aisle cell, so that a lot's layout shows.
enum class CellState { Absent, Free, VacantBay, Reserved, Occupied, Failed };
Rgba cell_colour(CellState s);

struct PictureOptions {
  double every_s = 5.0;  // simulated seconds between frames
  int width = 800;       // view size in pixels
  int height = 800;
  int frame_delay_cs = 10;  // GIF: hundredths of a second per frame
  int gif_width = 480;      // GIF frames are scaled down to this (the PNGs keep the view size)
};

// How to start sumo-gui through libtraci: headless (xvfb-run, for frames) or on the
// display (--gui; pace it with SumoWorldParams::realtime). Throws std::runtime_error naming a
// missing program and its Debian package, or a missing display.
SessionOptions gui_session(bool headless, const PictureOptions& options);

struct Pictures {
  std::size_t frames = 0;
  std::filesystem::path gif;
};

// The most frames an animation holds; a longer run's takes every k-th frame.
inline constexpr std::size_t kMaxAnimationFrames = 200;

// DIR/frames/frame_NNNNN.png -> DIR/run.gif (at most kMaxAnimationFrames of them). Throws std::runtime_error if there is
// no frame, ChildError (core/child_process.hpp) with the end of convert's output if
// it fails.
Pictures make_animation(const std::filesystem::path& dir, const PictureOptions& options);

}  // namespace afada::sumo
