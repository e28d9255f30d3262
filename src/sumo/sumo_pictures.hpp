// Pictures of a SUMO run (issue 4, §5): stock sumo-gui replays the run folder's
// replay.sumocfg headless (under xvfb-run) and takes a PNG every few seconds; the
// frames become an animated GIF with ImageMagick's convert. No libsumo here: only
// Debian's programs (sumo-gui, xvfb-run, convert).
#pragma once

#include <filesystem>
#include <string>

namespace afada::sumo {

struct ScreenshotOptions {
  double every_s = 5.0;  // simulated seconds between frames
  double from_s = 0.0;   // SUMO time of the first frame
  double to_s = 0.0;     // and the last
  int width = 800;       // window size in pixels
  int height = 800;
  int frame_delay_cs = 10;  // GIF: hundredths of a second per frame
  int gif_width = 480;      // GIF frames are scaled down to this (the PNGs keep the window size)
};

struct Pictures {
  std::size_t frames = 0;
  std::filesystem::path gif;
};

// Writes DIR/frames/frame_NNNNN.png and DIR/run.gif from DIR/replay.sumocfg.
// Throws std::runtime_error naming the missing program (and its Debian package)
// or quoting the tool's output if a step fails.
Pictures make_pictures(const std::filesystem::path& dir, const ScreenshotOptions& options);

}  // namespace afada::sumo
