#include "plots.hpp"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace pinhole::reproduce {

namespace {

// Colour map 0: white background, black axes, light grey grid, then the curves'.
constexpr PLINT kBlack = 1, kGrey = 2, kFirstCurve = 3;
const PLINT kRed[] = {255, 0, 215, 31, 214, 44, 148, 255, 23, 140};
const PLINT kGreen[] = {255, 0, 215, 119, 39, 160, 103, 127, 190, 86};
const PLINT kBlue[] = {255, 0, 215, 180, 40, 44, 189, 14, 207, 75};
constexpr int kCurveColours = 7;
// Pixels below the axes for the tick labels and the x label, and per legend entry.
constexpr double kLabelsPx = 100, kLegendLinePx = 34;
// Hershey symbols for the curves' markers: circle, square, triangle, diamond, star, ...
const char* const kSymbols[] = {"#(840)", "#(841)", "#(842)", "#(843)",
                                "#(844)", "#(845)", "#(846)"};

void log2_label(PLINT, PLFLT value, char* label, PLINT length, PLPointer) {
  const int e = static_cast<int>(std::lround(value));
  if (e >= 0)
    std::snprintf(label, static_cast<std::size_t>(length), "%d", 1 << e);
  else
    std::snprintf(label, static_cast<std::size_t>(length), "1/%d", 1 << -e);
}

std::pair<double, double> padded(double lo, double hi) {
  if (!(hi > lo)) return {lo - 1, hi + 1};
  const double pad = 0.06 * (hi - lo);
  return {lo - pad, hi + pad};
}

void draw_panel(const Panel& p, double height_px) {
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  auto x_of = [&](double x) { return p.log2_x ? std::log2(x) : x; };
  for (const Series& s : p.series) {
    for (double x : s.x) x_lo = std::min(x_lo, x_of(x)), x_hi = std::max(x_hi, x_of(x));
    for (double y : s.y) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
  }
  if (p.reference_y) y_lo = std::min(y_lo, *p.reference_y), y_hi = std::max(y_hi, *p.reference_y);
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  const auto [xa, xb] =
      p.log2_x ? std::pair<double, double>{x_lo - 0.3, x_hi + 0.3} : padded(x_lo, x_hi);
  const auto [ya, yb] = p.y_range ? *p.y_range : padded(y_lo, y_hi);

  pladv(0);
  // Room below the axes for the tick labels and the x label (kLabelsPx), then the legend, one entry
  // a line.
  const int rows = static_cast<int>(p.series.size());
  const double bottom = (kLabelsPx + kLegendLinePx * rows + 24.0) / height_px;
  plvpor(0.15, 0.97, bottom, 0.92);
  // A log2 axis is of sizes that shrink: largest on the left.
  if (p.log2_x)
    plwind(xb, xa, ya, yb);
  else
    plwind(xa, xb, ya, yb);
  plschr(0, 0.75);
  const char* x_options = p.log2_x ? "bcnto" : "bcnst";
  if (p.log2_x) plslabelfunc(log2_label, nullptr);
  plcol0(kGrey);
  plbox(p.log2_x ? "g" : "g", p.log2_x ? 1.0 : 0.0, 0, "g", 0, 0);
  plcol0(kBlack);
  plbox(x_options, p.log2_x ? 1.0 : 0.0, 0, "bcnstv", 0, 0);
  if (p.log2_x) plslabelfunc(nullptr, nullptr);
  plschr(0, 0.85);
  pllab(p.x_label.c_str(), p.y_label.c_str(), p.title.c_str());
  if (p.reference_y) {
    const PLFLT xs[] = {xa, xb}, ys[] = {*p.reference_y, *p.reference_y};
    pllsty(2);
    plline(2, xs, ys);
    pllsty(1);
  }

  const int n = static_cast<int>(p.series.size());
  std::vector<PLINT> opt(n), text_colour(n, kBlack), line_colour(n), line_style(n),
      symbol_colour(n), symbol_count(n, 1);
  std::vector<PLFLT> line_width(n, 2.0), symbol_scale(n);
  std::vector<const char*> text(n), symbol(n);
  for (int i = 0; i < n; ++i) {
    const Series& s = p.series[i];
    const PLINT colour = kFirstCurve + i % kCurveColours;
    std::vector<PLFLT> xs, ys;
    for (std::size_t k = 0; k < s.x.size(); ++k) xs.push_back(x_of(s.x[k])), ys.push_back(s.y[k]);
    // A dense curve reads better as a line alone.
    const bool markers = !s.line_only && xs.size() <= 40;
    plcol0(colour);
    plwidth(2.0);
    pllsty(s.line_only ? 2 : 1);
    if (!s.points_only && xs.size() > 1)
      plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
    pllsty(1);
    plwidth(1.0);
    plssym(0, s.points_only ? 1.4 : 0.9);
    if (markers) plstring(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), kSymbols[i % 7]);
    opt[i] = s.points_only ? PL_LEGEND_SYMBOL
             : markers     ? (PL_LEGEND_LINE | PL_LEGEND_SYMBOL)
                           : PL_LEGEND_LINE;
    text[i] = s.label.c_str();
    line_colour[i] = symbol_colour[i] = colour;
    line_style[i] = s.line_only ? 2 : 1;
    symbol_scale[i] = s.points_only ? 1.4 : 0.9;
    symbol[i] = kSymbols[i % 7];
  }
  PLFLT legend_width = 0, legend_height = 0;
  plcol0(kBlack);
  plschr(0, 0.8);
  // Below the x label, so that no curve hides behind it.
  const double below = (kLabelsPx / height_px) / (0.92 - bottom);  // in the viewport's heights
  pllegend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_OUTSIDE | PL_POSITION_BOTTOM, 0.0, below, 0.08, 0, kBlack, 1, 0, 0, n,
           opt.data(), 1.0, 0.8, 1.9, 0.0, text_colour.data(), text.data(), nullptr, nullptr,
           nullptr, nullptr, line_colour.data(), line_style.data(), line_width.data(),
           symbol_colour.data(), symbol_scale.data(), symbol_count.data(), symbol.data());
}

}  // namespace

void draw_figure(const Figure& f) {
  const int panels = static_cast<int>(f.panels.size());
  const int width = f.width_px > 0 ? f.width_px : 760 * panels;
  std::size_t entries = 0;
  for (const Panel& p : f.panels) entries = std::max(entries, p.series.size());
  const int height =
      f.height_px > 0 ? f.height_px : 420 + static_cast<int>(kLegendLinePx * entries + kLabelsPx);
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("pngcairo");
  plsfnam(f.file.c_str());
  const std::string geometry = std::to_string(width) + "x" + std::to_string(height);
  plsetopt("geometry", geometry.c_str());
  plscmap0(kRed, kGreen, kBlue, 3 + kCurveColours);
  plssub(panels, 1);
  plinit();
  for (const Panel& p : f.panels) draw_panel(p, height);
  plend1();
  std::FILE* check = std::fopen(f.file.c_str(), "rb");
  if (!check) throw std::runtime_error(f.file.string() + ": PLplot did not write the plot");
  std::fclose(check);
}

}  // namespace pinhole::reproduce
