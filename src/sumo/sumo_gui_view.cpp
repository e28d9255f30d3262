#include "sumo/sumo_gui_view.hpp"

#include <fmt/format.h>

#include <exception>
#include <stdexcept>
#include <utility>

namespace afada::sumo {

SumoGuiView::SumoGuiView(const NetworkCells& cells, double cell_size_m, SumoApi& api, ErrorNote note_error)
    : cells_(cells), cell_size_m_(cell_size_m), api_(api), note_error_(std::move(note_error)) {}

void SumoGuiView::paint_cells(std::function<Rgba(Position)> colour_of) {
  colour_of_ = std::move(colour_of);
  const GridMap& map = cells_.map();
  const double s = cell_size_m_, half = 0.4 * s;  // the roads show between neighbours
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!cells_.has(p)) continue;
      const double cx = x * s, cy = (map.height() - 1 - y) * s;  // the junction (sumo_network.cpp)
      PaintedCell cell{p, fmt::format("cell_{}_{}", x, y), colour_of_(p)};
      try {
        api_.add_polygon(
            cell.polygon,
            {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}},
            cell.colour, 50);  // over the roads, under the vehicles
      } catch (const std::exception& e) {
        note_error_(fmt::format("cannot draw {}: {}", to_string(p), e.what()));
        continue;
      }
      painted_.push_back(std::move(cell));
    }
  }
}

void SumoGuiView::take_frames(const FrameOptions& frames) {
  if (!(frames.every_s > 0.0)) throw std::invalid_argument("SumoGuiView::take_frames: every_s must be > 0");
  frames_ = frames;
  std::filesystem::create_directories(frames_.dir);
  try {
    api_.set_scheme("real world");
  } catch (const std::exception& e) {
    note_error_(fmt::format("no sumo-gui view for frames: {}", e.what()));
  }
  if (scenario_begun_) next_frame_s_ = api_.time();
}

void SumoGuiView::begin_scenario(double t_s) {
  scenario_begun_ = true;
  if (frames_.every_s > 0.0) next_frame_s_ = t_s;
}

void SumoGuiView::recolour() {
  for (PaintedCell& cell : painted_) {
    const Rgba now = colour_of_(cell.cell);
    if (now == cell.colour) continue;
    cell.colour = now;
    try {
      api_.set_polygon_colour(cell.polygon, now);
    } catch (const std::exception& e) {
      note_error_(fmt::format("cannot colour {}: {}", to_string(cell.cell), e.what()));
    }
  }
}

void SumoGuiView::after_step(double t_s) {
  recolour();
  if (!next_frame_s_ || t_s + 1e-9 < *next_frame_s_) return;
  try {
    // sumo-gui saves it when it next draws the view, at the end of the next step.
    api_.screenshot((frames_.dir / fmt::format("frame_{:05d}.png", frames_taken_)).string(), frames_.width,
                    frames_.height);
    ++frames_taken_;
    *next_frame_s_ += frames_.every_s;
  } catch (const std::exception& e) {
    note_error_(fmt::format("no screenshot: {}", e.what()));
    next_frame_s_.reset();  // one message, not one per frame
  }
}

}  // namespace afada::sumo
