#include "experiments/heat_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/xml_text.hpp"
#include "stats/box_plot.hpp"

namespace afada {

namespace {

constexpr double kCellW = 92;
constexpr double kCellH = 44;
constexpr double kLeft = 70;    // row labels and the y label
constexpr double kTop = 70;     // title, panel title, column labels
constexpr double kBottom = 62;  // x label and legend
constexpr double kPanelGap = 40;

std::string px(double v) { return fmt::format("{:.1f}", v); }

// White to `to` by t in [0, 1].
std::string blend(int r, int g, int b, double t) {
  const auto mix = [t](int c) { return static_cast<int>(std::lround(255.0 + (c - 255.0) * t)); };
  return fmt::format("#{:02x}{:02x}{:02x}", mix(r), mix(g), mix(b));
}

std::string colour_of(double v, double scale) {
  const double t = std::clamp(std::abs(v) / scale, 0.0, 1.0);
  return v >= 0 ? blend(0x4c, 0x72, 0xb0, t) : blend(0xdd, 0x84, 0x52, t);
}

}  // namespace

std::string heat_map_svg(const HeatMapSpec& spec) {
  double width = kLeft + 20;
  double plot_h = 0;
  for (const HeatPanel& p : spec.panels) {
    width += kCellW * static_cast<double>(p.columns.size()) + kPanelGap;
    plot_h = std::max(plot_h, kCellH * static_cast<double>(p.rows.size()));
  }
  const double height = kTop + plot_h + kBottom;
  std::string svg = svg_header(width, height, spec.title);
  svg += fmt::format("<text x=\"16\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {0})\">{1}</text>\n",
                     px(kTop + plot_h / 2), xml_escape(spec.y_label));
  double x0 = kLeft;
  for (const HeatPanel& p : spec.panels) {
    const double w = kCellW * static_cast<double>(p.columns.size());
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n",
                       px(x0 + w / 2), px(kTop - 30), xml_escape(p.title));
    for (std::size_t c = 0; c < p.columns.size(); ++c) {
      svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                         px(x0 + kCellW * (static_cast<double>(c) + 0.5)), px(kTop - 8), xml_escape(p.columns[c]));
    }
    for (std::size_t r = 0; r < p.rows.size(); ++r) {
      const double y = kTop + kCellH * static_cast<double>(r);
      svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", px(x0 - 6), px(y + kCellH / 2 + 4),
                         xml_escape(p.rows[r]));
      for (std::size_t c = 0; c < p.columns.size(); ++c) {
        const double x = x0 + kCellW * static_cast<double>(c);
        const std::optional<HeatCell>& cell = r < p.cells.size() && c < p.cells[r].size() ? p.cells[r][c]
                                                                                           : std::optional<HeatCell>();
        const std::string fill = cell ? colour_of(cell->value, spec.scale) : std::string("#eee");
        svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"{}\" "
                           "stroke-width=\"{}\"/>\n",
                           px(x + 1), px(y + 1), px(kCellW - 2), px(kCellH - 2), fill,
                           cell && cell->marked ? "#000" : "#bbb", cell && cell->marked ? "2.5" : "1");
        if (!cell) continue;
        svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(x + kCellW / 2),
                           px(y + 18), xml_escape(cell->line1));
        svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"10\">{}</text>\n",
                           px(x + kCellW / 2), px(y + 33), xml_escape(cell->line2));
      }
    }
    x0 += w + kPanelGap;
  }
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(width / 2),
                     px(kTop + plot_h + 22), xml_escape(spec.x_label));
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"10\">{}</text>\n", px(width / 2),
                     px(kTop + plot_h + 44), xml_escape(spec.legend));
  svg += "</svg>\n";
  return svg;
}

}  // namespace afada
