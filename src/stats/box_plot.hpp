// Box plots as SVG for the paper's evaluation (§V-C shows its steps as box plots),
// written by hand: the same data give the same bytes (coordinates rounded to 0.1 px,
// no timestamps, no plotting library at run time).
//
// A box spans the first to the third quartile (type 7: linear interpolation between
// order statistics, the default of R and numpy), with a line at the median; the
// whiskers reach the most extreme values within 1.5 IQR of the box (Tukey), and
// values beyond are drawn as dots.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace afada {

struct BoxStats {
  std::size_t n = 0;
  double q1 = 0;
  double median = 0;
  double q3 = 0;
  double whisker_low = 0;        // smallest value >= q1 - 1.5 IQR
  double whisker_high = 0;       // largest value <= q3 + 1.5 IQR
  std::vector<double> outliers;  // ascending
};

// Quartiles by stats::quantile (src/stats/summary.hpp). Throws std::invalid_argument
// for no values or NaN.
BoxStats box_stats(std::vector<double> values);

struct BoxSeries {
  std::string label;           // under the box, e.g. "AFADA"
  std::string colour;          // SVG colour of the box, e.g. "#4c72b0"
  std::vector<double> values;  // may be empty: no box, only the note
  std::string note;            // under the label, e.g. "n=28, 2 failed"
};

struct BoxGroup {
  std::string label;  // under its boxes, e.g. "q = 0.05"
  std::vector<BoxSeries> series;
};

struct BoxPlotSpec {
  std::string title;
  std::string y_label;
  std::vector<BoxGroup> groups;
};

std::string box_plot_svg(const BoxPlotSpec& spec);

// The opening of the plots' SVG documents (box plots, experiments/heat_map.hpp): the
// root element, a white background and the title centred on top; pixels as "%.1f".
std::string svg_header(double width, double height, const std::string& title);

// The axes of afada's SVG plots (this one and parking/capacity_plot.hpp): a tick
// step of 1, 2 or 5 times a power of ten giving at most ~`ticks` ticks over
// `span`, and a tick's label (a whole number without decimals).
double tick_step(double span, double ticks = 8.0);
std::string tick_label(double v);

}  // namespace afada
