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

std::string curve_plot_svg(const CurvePlotSpec& spec) {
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
  Axis xa = axis_to(x_hi);
  if (x_lo > xa.step) xa.lo = std::floor(x_lo / xa.step) * xa.step - xa.step;
  const Axis ya = axis_to(y_hi * 1.05);
  const auto X = [&](double v) { return kLeft + kPlotW * (v - xa.lo) / (xa.hi - xa.lo); };
  const auto Y = [&](double v) { return kTop + kPlotH * (1.0 - (v - ya.lo) / (ya.hi - ya.lo)); };
  const double width = kLeft + kPlotW + kLegendW;
  const double height = kTop + kPlotH + kBottom;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} "
      "{1:.0f}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n",
      width, height);
  svg += fmt::format("<text x=\"{}\" y=\"22\" font-size=\"14\">{}</text>\n", px(kLeft), xml_escape(spec.title));
  // Grid and ticks.
  for (double v = ya.lo; v <= ya.hi + 1e-9 * ya.hi; v += ya.step) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#ddd\"/>\n", px(kLeft), px(Y(v)),
                       px(kLeft + kPlotW));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", px(kLeft - 6), px(Y(v) + 4),
                       tick_label(v));
  }
  for (double v = xa.lo; v <= xa.hi + 1e-9 * xa.hi; v += xa.step) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#ddd\"/>\n", px(X(v)), px(kTop),
                       px(kTop + kPlotH));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(X(v)), px(kTop + kPlotH + 16),
                       tick_label(v));
  }
  svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>\n", px(kLeft),
                     px(kTop), px(kPlotW), px(kPlotH));
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(kLeft + kPlotW / 2),
                     px(kTop + kPlotH + 38), xml_escape(spec.x_label));
  svg += fmt::format("<text transform=\"translate(16 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                     px(kTop + kPlotH / 2), xml_escape(spec.y_label));
  double legend_y = kTop + 8;
  const double legend_x = kLeft + kPlotW + 16;
  if (spec.demand_line) {
    const double top = std::min(xa.hi, ya.hi);
    svg += fmt::format(
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#888\" stroke-dasharray=\"2 3\" "
        "stroke-width=\"1.5\"/>\n",
        px(X(xa.lo)), px(Y(xa.lo)), px(X(top)), px(Y(top)));
    svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#888\" stroke-dasharray=\"2 3\" "
        "stroke-width=\"1.5\"/>"
        "<text x=\"{3}\" y=\"{4}\">demand (arrivals per hour)</text>\n",
        px(legend_x), px(legend_y), px(legend_x + 24), px(legend_x + 30), px(legend_y + 4));
    legend_y += 18;
  }
  std::size_t k = 0;
  for (const Curve& c : spec.curves) {
    const char* colour = kColours[k++ % (sizeof kColours / sizeof kColours[0])];
    if (c.points.empty()) continue;
    std::string band, line;
    for (const CurvePoint& p : c.points) band += fmt::format("{},{} ", px(X(p.x)), px(Y(p.hi)));
    for (auto it = c.points.rbegin(); it != c.points.rend(); ++it) {
      band += fmt::format("{},{} ", px(X(it->x)), px(Y(it->lo)));
    }
    for (const CurvePoint& p : c.points) line += fmt::format("{},{} ", px(X(p.x)), px(Y(p.median)));
    band.pop_back();
    line.pop_back();
    const std::string dash = c.dashed ? " stroke-dasharray=\"6 3\"" : "";
    svg += fmt::format("<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"0.18\" stroke=\"none\"/>\n", band, colour);
    svg +=
        fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{}/>\n", line, colour, dash);
    for (const CurvePoint& p : c.points) {
      svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n", px(X(p.x)), px(Y(p.median)), colour);
    }
    svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"{4}/><text x=\"{5}\" "
        "y=\"{6}\">{7}</text>\n",
        px(legend_x), px(legend_y), px(legend_x + 24), colour, dash, px(legend_x + 30), px(legend_y + 4),
        xml_escape(c.label));
    legend_y += 18;
  }
  svg += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#666\">line: median over seeds; band: min to max</text>\n",
                     px(legend_x), px(legend_y + 8));
  svg += "</svg>\n";
  return svg;
}

}  // namespace afada::parking
