// What `pinhole measure` reads from its options and the stack, for either method.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "measure_args.hpp"

namespace pinhole::cli {

int channel_index(const acquisition::StackInfo& info, const std::string& wanted) {
  if (wanted.empty()) return 0;
  for (int c = 0; c < info.size_c; ++c) {
    if (info.channel_names[c] == wanted) return c;
  }
  std::size_t used = 0;
  int index = -1;
  try {
    index = std::stoi(wanted, &used);
  } catch (const std::exception&) {
  }
  if (used != wanted.size() || index < 0 || index >= info.size_c) {
    std::string names;
    for (int c = 0; c < info.size_c; ++c)
      names += (c ? ", " : "") + std::to_string(c) + "=" + info.channel_names[c];
    throw BadInput("--channel " + wanted + ": no such channel (the stack has " + names + ")");
  }
  return index;
}

std::array<double, 3> parse_triple(const std::string& text, const std::string& option,
                                   bool allow_zero) {
  std::array<double, 3> v{};
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  const bool parsed = static_cast<bool>(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) && c1 == ',' &&
                      c2 == ',' && (in >> std::ws).eof();
  bool in_range = true;
  for (double x : v) in_range &= std::isfinite(x) && (allow_zero ? x >= 0 : x > 0);
  if (!parsed || !in_range) {
    throw BadInput(option + " " + text + ": expected three " +
                   (allow_zero ? "non-negative" : "positive") + " numbers X,Y,Z in um");
  }
  return v;
}

std::array<double, 3> voxel_size(const acquisition::StackInfo& info, const std::string& given) {
  if (!given.empty()) return parse_triple(given, "--voxel-um", false);
  if (!info.voxel_um.complete()) {
    throw BadInput(
        info.path.string() +
        ": the file does not give the voxel size in physical units; pass --voxel-um X,Y,Z");
  }
  return {*info.voxel_um.x, *info.voxel_um.y, *info.voxel_um.z};
}

std::vector<double> iso_levels(const std::string& text) {
  std::vector<double> levels;
  if (text == "auto") return levels;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(',', begin);
    const std::string item =
        text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    std::size_t used = 0;
    double level = 0;
    try {
      level = std::stod(item, &used);
    } catch (const std::exception&) {
    }
    if (item.empty() || used != item.size() || !std::isfinite(level)) {
      throw BadInput("--iso " + text +
                     ": expected 'auto', a number, or numbers separated by commas");
    }
    if (std::find(levels.begin(), levels.end(), level) != levels.end()) {
      throw BadInput("--iso " + text + ": level " + item + " is given twice");
    }
    levels.push_back(level);
    if (end == std::string::npos) return levels;
    begin = end + 1;
  }
}

processing::SliceView plane_view(const drivers::Frame& plane) {
  return processing::SliceView{static_cast<int>(plane.width), static_cast<int>(plane.height),
                               plane.format == drivers::PixelFormat::Mono16 ? 16 : 8,
                               plane.pixels.data(), 0};
}

}  // namespace pinhole::cli
