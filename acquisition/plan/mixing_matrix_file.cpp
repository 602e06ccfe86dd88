#include "pinhole/acquisition/plan/mixing_matrix_file.hpp"

#include <fmt/format.h>

#include <fstream>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition {

using drivers::ConfigNode;

namespace {

std::array<std::string, 2> read_pair(const ConfigNode& node) {
  const std::vector<ConfigNode> items = node.elements();
  if (items.size() != 2) node.fail(fmt::format("must list 2 names (got {})", items.size()));
  std::array<std::string, 2> pair{items[0].as_string(), items[1].as_string()};
  if (pair[0].empty() || pair[1].empty()) node.fail("must not hold an empty name");
  return pair;
}

std::array<std::array<double, 2>, 2> read_square(const ConfigNode& node) {
  const std::vector<ConfigNode> rows = node.elements();
  if (rows.size() != 2) {
    node.fail(fmt::format(
        "must be a 2 x 2 matrix, [[a, b], [c, d]] (got {} rows): unmixing separates two channels",
        rows.size()));
  }
  std::array<std::array<double, 2>, 2> m{};
  for (std::size_t r = 0; r < 2; ++r) {
    const std::vector<double> row = rows[r].as_numbers();
    if (row.size() != 2)
      rows[r].fail(fmt::format("must be a row of 2 numbers (got {})", row.size()));
    m[r] = {row[0], row[1]};
  }
  return m;
}

}  // namespace

int MixingMatrixFile::channel_index(const std::string& channel) const {
  for (int i = 0; i < 2; ++i)
    if (channels[static_cast<std::size_t>(i)] == channel) return i;
  return -1;
}

MixingMatrixFile load_mixing_matrix(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw drivers::ConfigError(path.string(), 0, 0, "", "no such bleed-through matrix file");
  const ConfigNode root = ConfigNode::load_file(path);
  if (!root.is_map()) root.fail("must be a bleed-through matrix (kind: bleedthrough-matrix)");
  root.allow_only({"kind", "channels", "dyes", "mixing", "standard_error", "calibration"});
  if (root.string("kind") != "bleedthrough-matrix") {
    root.child("kind").fail(
        "must be 'bleedthrough-matrix' (pinhole calibrate bleedthrough writes it)");
  }
  MixingMatrixFile file;
  file.source = path;
  file.channels = read_pair(root.child("channels"));
  if (file.channels[0] == file.channels[1])
    root.child("channels").fail("must name two different channels");
  file.dyes = root.has("dyes") ? read_pair(root.child("dyes")) : std::array<std::string, 2>{};
  file.matrix.m = read_square(root.child("mixing"));
  if (const std::string problem = processing::mixing_matrix_problem(file.matrix);
      !problem.empty()) {
    root.child("mixing").fail("is refused: " + problem);
  }
  if (root.has("standard_error")) file.standard_error = read_square(root.child("standard_error"));
  if (auto list = root.optional_child("calibration")) {
    for (const ConfigNode& entry : list->elements()) {
      entry.allow_only({"dye", "stack", "voxels", "slope", "standard_error", "own_background",
                        "other_background", "own_level"});
      BleedThroughCalibration c;
      c.dye = entry.string_or("dye", "");
      c.stack = entry.string_or("stack", "");
      c.fit.voxels = static_cast<std::uint64_t>(std::max(0LL, entry.integer_or("voxels", 0)));
      c.fit.slope = entry.number_or("slope", 0.0);
      c.fit.standard_error = entry.number_or("standard_error", 0.0);
      c.fit.own_background = entry.number_or("own_background", 0.0);
      c.fit.other_background = entry.number_or("other_background", 0.0);
      c.fit.own_level = entry.number_or("own_level", 0.0);
      file.calibration.push_back(c);
    }
  }
  return file;
}

void write_mixing_matrix(const MixingMatrixFile& file, const std::filesystem::path& path) {
  std::string text = fmt::format(
      "# Bleed-through of each dye into the other channel (pinhole calibrate bleedthrough).\n"
      "# mixing[c][d]: dye d's signal in channel c per unit of its signal in its own channel;\n"
      "# unmixing applies the inverse to every voxel pair (docs/measurement.md).\n"
      "kind: bleedthrough-matrix\n"
      "channels: [\"{}\", \"{}\"]\n"
      "dyes: [\"{}\", \"{}\"]\n"
      "mixing:\n  - [{:.6g}, {:.6g}]\n  - [{:.6g}, {:.6g}]\n"
      "standard_error:\n  - [{:.3g}, {:.3g}]\n  - [{:.3g}, {:.3g}]\n",
      file.channels[0], file.channels[1], file.dyes[0], file.dyes[1], file.matrix.m[0][0],
      file.matrix.m[0][1], file.matrix.m[1][0], file.matrix.m[1][1], file.standard_error[0][0],
      file.standard_error[0][1], file.standard_error[1][0], file.standard_error[1][1]);
  if (!file.calibration.empty()) text += "calibration:\n";
  for (const BleedThroughCalibration& c : file.calibration) {
    text += fmt::format(
        "  - {{dye: \"{}\", stack: \"{}\", voxels: {}, slope: {:.6g}, standard_error: {:.3g}, "
        "own_background: {:.4g}, other_background: {:.4g}, own_level: {:.4g}}}\n",
        c.dye, c.stack.string(), c.fit.voxels, c.fit.slope, c.fit.standard_error,
        c.fit.own_background, c.fit.other_background, c.fit.own_level);
  }
  std::ofstream out(path);
  out << text;
  if (!out.flush())
    throw std::runtime_error(path.string() + ": cannot write the bleed-through matrix");
}

}  // namespace pinhole::acquisition
