// Heat maps as SVG for the sensitivity of the paper's finding (docs/paper-evaluation.md):
// panels of a table of cells, each coloured by a signed value on a diverging scale
// (blue above zero, orange below, white at zero) with two short lines of text.
// Written by hand in the box plots' style (stats/box_plot.hpp): the same data
// give the same bytes.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace afada {

struct HeatCell {
  double value = 0;    // decides the colour; |value| >= the spec's scale is full colour
  std::string line1;   // e.g. "+2 / +1.3"
  std::string line2;   // e.g. "P 0.03"
  bool marked = false; // drawn with a heavy frame (e.g. significant)
};

struct HeatPanel {
  std::string title;
  std::vector<std::string> columns;                     // left to right
  std::vector<std::string> rows;                        // top to bottom
  std::vector<std::vector<std::optional<HeatCell>>> cells;  // [row][column]; none: left blank
};

struct HeatMapSpec {
  std::string title;
  std::string x_label;  // under the columns
  std::string y_label;  // beside the rows
  std::string legend;   // under the panels
  double scale = 1.0;   // > 0
  std::vector<HeatPanel> panels;  // side by side
};

std::string heat_map_svg(const HeatMapSpec& spec);

}  // namespace afada
