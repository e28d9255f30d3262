// Curves against demand as SVG, written by afada itself (as the box plots of
// stats/box_plot.hpp): one line per series through its medians, its spread
// over seeds (minimum to maximum) as a band, and optionally the demand line y = x.
#pragma once

#include <string>
#include <vector>

namespace afada::parking {

struct CurvePoint {
  double x = 0.0;
  double median = 0.0, lo = 0.0, hi = 0.0;  // lo <= median <= hi
};

struct Curve {
  std::string label;
  std::vector<CurvePoint> points;  // increasing x
  bool dashed = false;
};

struct CurvePlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Curve> curves;
  bool demand_line = false;  // y = x, labelled "demand"
};

// A standalone SVG document; the same spec gives the same bytes.
std::string curve_plot_svg(const CurvePlotSpec& spec);

}  // namespace afada::parking
