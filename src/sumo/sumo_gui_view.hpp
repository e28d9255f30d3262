// What sumo-gui shows of a SUMO run: every cell drawn as a filled square under the
// roads, coloured by its state after every step, and screenshots of the view
// (docs/sumo-backend.md, "Pictures"). Needs libtraci with sumo-gui.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/ids.hpp"
#include "sumo/sumo_api.hpp"
#include "sumo_files/sumo_network.hpp"

namespace afada::sumo {

// Screenshots of sumo-gui's view: frame_00000.png, frame_00001.png, ... into
// `dir`, one every `every_s` from the scenario's start.
struct FrameOptions {
  double every_s = 0.0;
  std::filesystem::path dir;
  int width = 800;
  int height = 800;
};

class SumoGuiView {
 public:
  using ErrorNote = std::function<void(const std::string&)>;
  // `cells` and `api` must outlive the view; what SUMO refuses goes to `note_error`.
  SumoGuiView(const NetworkCells& cells, double cell_size_m, SumoApi& api, ErrorNote note_error);

  // Draws every cell, coloured by `colour_of` (asked again after every step; only
  // changes are sent to SUMO).
  void paint_cells(std::function<Rgba(Position)> colour_of);
  // Takes frames from the scenario's start on (begin_scenario), or from now if it
  // has begun.
  void take_frames(const FrameOptions& frames);
  void begin_scenario(double t_s);
  // After SUMO's step to `t_s`: the cells recoloured, and a frame if one is due.
  void after_step(double t_s);
  std::size_t frames_taken() const { return frames_taken_; }

 private:
  struct PaintedCell {
    Position cell;
    std::string polygon;
    Rgba colour;
  };
  void recolour();

  const NetworkCells& cells_;
  double cell_size_m_;
  SumoApi& api_;
  ErrorNote note_error_;
  std::function<Rgba(Position)> colour_of_;
  std::vector<PaintedCell> painted_;
  FrameOptions frames_;
  bool scenario_begun_ = false;
  std::optional<double> next_frame_s_;
  std::size_t frames_taken_ = 0;
};

}  // namespace afada::sumo
