#include "parking/capacity_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/xml_text.hpp"
#include "stats/box_plot.hpp"

namespace afada::parking {

namespace {

// Layout, pixels.
constexpr double kLeft = 70;
constexpr double kTop = 40;
constexpr double kPlotW = 520;
constexpr double kPlotH = 300;
constexpr double kLegendW = 290;
constexpr double kBottom = 50;

// Colour-blind-safe (Okabe and Ito), one per curve, in order.
constexpr const char* kColours[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                    "#e69f00", "#56b4e9", "#000000", "#f0e442"};

std::string px(double v) { return fmt::format("{:.1f}", v); }

struct Axis {
  double lo = 0.0, hi = 1.0, step = 1.0;
};

// From 0 (every quantity here is a count, a rate or a time) to a round top.
Axis axis_to(double top) {
  Axis a;
  a.step = tick_step(std::max(top, 1.0), 6.0);
  a.hi = std::max(a.step, std::ceil(top / a.step) * a.step);
  return a;
}

}  // namespace

namespace {

// The plot's axes and its mapping from values to pixels.
struct Frame {
  Axis x, y;
  double X(double v) const { return kLeft + kPlotW * (v - x.lo) / (x.hi - x.lo); }
  double Y(double v) const { return kTop + kPlotH * (1.0 - (v - y.lo) / (y.hi - y.lo)); }
};

Frame frame_of(const CurvePlotSpec& spec) {
  double x_lo = 0.0, x_hi = 0.0, y_hi = 0.0;
  bool any = false;
  for (const Curve& c : spec.curves) {
    for (const CurvePoint& p : c.points) {
      x_lo = any ? std::min(x_lo, p.x) : p.x;
      x_hi = any ? std::max(x_hi, p.x) : p.x;
      y_hi = std::max(y_hi, p.hi);
      any = true;
    }
  }
  if (spec.demand_line) y_hi = std::max(y_hi, x_hi);
  Frame f{axis_to(x_hi), axis_to(y_hi * 1.05)};
  if (x_lo > f.x.step) f.x.lo = std::floor(x_lo / f.x.step) * f.x.step - f.x.step;
  return f;
}

// Grid lines, ticks, the plot's border and the axis labels.
std::string axes_svg(const Frame& f, const CurvePlotSpec& spec) {
  std::string svg;
  for (double v = f.y.lo; v <= f.y.hi + 1e-9 * f.y.hi; v += f.y.step) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#ddd\"/>\n", px(kLeft), px(f.Y(v)),
                       px(kLeft + kPlotW));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", px(kLeft - 6), px(f.Y(v) + 4),
                       tick_label(v));
  }
  for (double v = f.x.lo; v <= f.x.hi + 1e-9 * f.x.hi; v += f.x.step) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#ddd\"/>\n", px(f.X(v)), px(kTop),
                       px(kTop + kPlotH));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(f.X(v)),
                       px(kTop + kPlotH + 16), tick_label(v));
  }
  svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>\n", px(kLeft),
                     px(kTop), px(kPlotW), px(kPlotH));
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(kLeft + kPlotW / 2),
                     px(kTop + kPlotH + 38), xml_escape(spec.x_label));
  svg += fmt::format("<text transform=\"translate(16 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                     px(kTop + kPlotH / 2), xml_escape(spec.y_label));
  return svg;
}

constexpr double kLegendX = kLeft + kPlotW + 16;

// The diagonal "let in = demand" and its legend entry at `legend_y`.
std::string demand_line_svg(const Frame& f, double legend_y) {
  const double top = std::min(f.x.hi, f.y.hi);
  std::string svg = fmt::format(
      "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#888\" stroke-dasharray=\"2 3\" "
      "stroke-width=\"1.5\"/>\n",
      px(f.X(f.x.lo)), px(f.Y(f.x.lo)), px(f.X(top)), px(f.Y(top)));
  svg += fmt::format(
      "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#888\" stroke-dasharray=\"2 3\" "
      "stroke-width=\"1.5\"/>"
      "<text x=\"{3}\" y=\"{4}\">demand (arrivals per hour)</text>\n",
      px(kLegendX), px(legend_y), px(kLegendX + 24), px(kLegendX + 30), px(legend_y + 4));
  return svg;
}

// One curve: its min-max band, its median line and points, its legend entry.
std::string curve_svg(const Frame& f, const Curve& c, const char* colour, double legend_y) {
  std::string band, line;
  for (const CurvePoint& p : c.points) band += fmt::format("{},{} ", px(f.X(p.x)), px(f.Y(p.hi)));
  for (auto it = c.points.rbegin(); it != c.points.rend(); ++it) {
    band += fmt::format("{},{} ", px(f.X(it->x)), px(f.Y(it->lo)));
  }
  for (const CurvePoint& p : c.points) line += fmt::format("{},{} ", px(f.X(p.x)), px(f.Y(p.median)));
  band.pop_back();
  line.pop_back();
  const std::string dash = c.dashed ? " stroke-dasharray=\"6 3\"" : "";
  std::string svg =
      fmt::format("<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"0.18\" stroke=\"none\"/>\n", band, colour);
  svg += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{}/>\n", line, colour, dash);
  for (const CurvePoint& p : c.points) {
    svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n", px(f.X(p.x)), px(f.Y(p.median)), colour);
  }
  svg += fmt::format(
      "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"{4}/><text x=\"{5}\" "
      "y=\"{6}\">{7}</text>\n",
      px(kLegendX), px(legend_y), px(kLegendX + 24), colour, dash, px(kLegendX + 30), px(legend_y + 4),
      xml_escape(c.label));
  return svg;
}

}  // namespace

std::string curve_plot_svg(const CurvePlotSpec& spec) {
  const Frame f = frame_of(spec);
  const double width = kLeft + kPlotW + kLegendW;
  const double height = kTop + kPlotH + kBottom;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} "
      "{1:.0f}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n",
      width, height);
  svg += fmt::format("<text x=\"{}\" y=\"22\" font-size=\"14\">{}</text>\n", px(kLeft), xml_escape(spec.title));
  svg += axes_svg(f, spec);
  double legend_y = kTop + 8;
  if (spec.demand_line) {
    svg += demand_line_svg(f, legend_y);
    legend_y += 18;
  }
  std::size_t k = 0;
  for (const Curve& c : spec.curves) {
    const char* colour = kColours[k++ % (sizeof kColours / sizeof kColours[0])];
    if (c.points.empty()) continue;
    svg += curve_svg(f, c, colour, legend_y);
    legend_y += 18;
  }
  svg += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#666\">line: median over seeds; band: min to max</text>\n",
                     px(kLegendX), px(legend_y + 8));
  svg += "</svg>\n";
  return svg;
}

}  // namespace afada::parking
