#include "stats/box_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/xml_text.hpp"
#include "stats/summary.hpp"

namespace afada {

namespace {

// Layout, pixels.
constexpr double kLeft = 70;  // y axis and its labels
constexpr double kRight = 20;
constexpr double kTop = 40;  // title
constexpr double kPlotH = 300;
constexpr double kBottom = 70;  // series labels, notes, group labels
constexpr double kBoxW = 34;
constexpr double kSlotW = 70;     // one series
constexpr double kGroupGap = 30;  // between groups

// 0.1 px is below what anyone sees and keeps the text short and stable.
std::string px(double v) { return fmt::format("{:.1f}", v); }

struct Axis {
  double lo = 0;
  double hi = 1;
  double step = 1;
  double y(double v) const { return kTop + kPlotH * (1.0 - (v - lo) / (hi - lo)); }
};

Axis axis_for(const BoxPlotSpec& spec) {
  double lo = 0;
  double hi = 0;
  bool any = false;
  for (const BoxGroup& g : spec.groups) {
    for (const BoxSeries& s : g.series) {
      for (double v : s.values) {
        lo = any ? std::min(lo, v) : v;
        hi = any ? std::max(hi, v) : v;
        any = true;
      }
    }
  }
  if (!any) return {};
  Axis a;
  a.step = tick_step(std::max(hi - lo, 1.0));
  a.lo = std::floor(lo / a.step) * a.step;
  a.hi = std::ceil(hi / a.step) * a.step;
  // A value on the frame would hide under it: one more tick on that side.
  if (a.lo == lo) a.lo -= a.step;
  if (a.hi == hi) a.hi += a.step;
  return a;
}

void draw_box(std::string& svg, const Axis& a, double cx, const BoxSeries& s) {
  if (s.values.empty()) return;
  const BoxStats b = box_stats(s.values);
  const double x0 = cx - kBoxW / 2;
  const double x1 = cx + kBoxW / 2;
  svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#333\"/>\n", px(cx),
                     px(a.y(b.whisker_high)), px(a.y(b.q3)));
  svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#333\"/>\n", px(cx), px(a.y(b.q1)),
                     px(a.y(b.whisker_low)));
  for (double w : {b.whisker_low, b.whisker_high}) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#333\"/>\n", px(cx - kBoxW / 4),
                       px(cx + kBoxW / 4), px(a.y(w)));
  }
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.6\" stroke=\"#333\"/>\n", px(x0),
      px(a.y(b.q3)), px(kBoxW), px(std::max(a.y(b.q1) - a.y(b.q3), 0.0)), xml_escape(s.colour));
  svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#000\" stroke-width=\"2\"/>\n", px(x0),
                     px(x1), px(a.y(b.median)));
  for (double o : b.outliers) {
    svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"2.5\" fill=\"none\" stroke=\"#333\"/>\n", px(cx), px(a.y(o)));
  }
}

}  // namespace

std::string tick_label(double v) {
  return std::abs(v - std::round(v)) < 1e-9 ? fmt::format("{:.0f}", v) : fmt::format("{:g}", v);
}

double tick_step(double span, double ticks) {
  const double raw = span / ticks;
  const double base = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * base >= raw) return m * base;
  }
  return 10.0 * base;
}

BoxStats box_stats(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("box_stats: no values");
  const stats::Summary s = stats::summarize(values);  // throws on NaN
  std::sort(values.begin(), values.end());
  BoxStats b;
  b.n = s.n;
  b.q1 = s.q1;
  b.median = s.median;
  b.q3 = s.q3;
  const double reach = 1.5 * (b.q3 - b.q1);
  b.whisker_low = b.q1;
  b.whisker_high = b.q3;
  for (double v : values) {
    if (v < b.q1 - reach || v > b.q3 + reach) {
      b.outliers.push_back(v);
    } else {
      b.whisker_low = std::min(b.whisker_low, v);
      b.whisker_high = std::max(b.whisker_high, v);
    }
  }
  return b;
}

std::string svg_header(double width, double height, const std::string& title) {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"#fff\"/>\n"
      "<text x=\"{2}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{3}</text>\n",
      px(width), px(height), px(width / 2), xml_escape(title));
}

std::string box_plot_svg(const BoxPlotSpec& spec) {
  double width = kLeft + kRight;
  for (const BoxGroup& g : spec.groups) width += kSlotW * static_cast<double>(g.series.size()) + kGroupGap;
  const double height = kTop + kPlotH + kBottom;
  const Axis a = axis_for(spec);
  std::string svg = svg_header(width, height, spec.title);
  // Grid lines and tick labels, then the y axis label.
  for (double v = a.lo; v <= a.hi + a.step / 2; v += a.step) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/>\n", px(kLeft),
                       px(width - kRight), px(a.y(v)));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", px(kLeft - 6), px(a.y(v) + 4),
                       tick_label(v));
  }
  svg += fmt::format("<text x=\"18\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\">{1}</text>\n",
                     px(kTop + kPlotH / 2), xml_escape(spec.y_label));
  svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#333\"/>\n", px(kLeft), px(kTop),
                     px(kTop + kPlotH));
  double x = kLeft + kGroupGap / 2;
  for (const BoxGroup& g : spec.groups) {
    const double group_w = kSlotW * static_cast<double>(g.series.size());
    for (std::size_t i = 0; i < g.series.size(); ++i) {
      const BoxSeries& s = g.series[i];
      const double cx = x + kSlotW * (static_cast<double>(i) + 0.5);
      draw_box(svg, a, cx, s);
      svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(cx), px(kTop + kPlotH + 16),
                         xml_escape(s.label));
      svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"9\">{}</text>\n", px(cx),
                         px(kTop + kPlotH + 29), xml_escape(s.note));
    }
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n",
                       px(x + group_w / 2), px(kTop + kPlotH + 50), xml_escape(g.label));
    x += group_w + kGroupGap;
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace afada
