#pragma once
// pinhole reproduce's plots, drawn with PLplot into PNG files (its cairo
// driver): panels side by side, axes labelled with units, a legend under each.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "studies.hpp"

namespace pinhole::reproduce {

struct Panel {
  std::string title;
  std::string x_label;  // with the unit, e.g. "iso level (grey value)"
  std::string y_label;
  std::vector<Series> series;
  bool log2_x = false;  // x on a log2 axis, ticks as 1, 1/2, 1/4, ..., largest on the left
  std::optional<std::pair<double, double>> y_range;  // default: the data's, with a margin
  std::optional<double> reference_y;                 // a dashed horizontal line (e.g. 0 % error)
};

struct Figure {
  std::filesystem::path file;  // .png
  std::vector<Panel> panels;   // side by side
  int width_px = 0;            // 0: 760 per panel
  int height_px = 0;           // 0: room for the plot and its legend
};

// Throws std::runtime_error when PLplot cannot write the file.
void draw_figure(const Figure& figure);

}  // namespace pinhole::reproduce
