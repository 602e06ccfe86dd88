#include <algorithm>
#include <cmath>
#include <sstream>

#include "pinhole/processing/dividing_cubes.hpp"

namespace pinhole::processing {

double min_cube_fraction(int levels) {
  return std::ldexp(1.0, -levels);
}

std::optional<int> levels_for_min_cube(double fraction) {
  for (int levels = 0; levels <= kMaxDividingLevels; ++levels) {
    if (fraction == min_cube_fraction(levels)) return levels;
  }
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, const DividingCubesSettings& s) {
  return os << "DividingCubesSettings{iso " << s.iso << ", levels " << s.levels << " (min cube 1/"
            << (1 << std::clamp(s.levels, 0, 30)) << " voxel), min_object " << s.min_object_um3
            << " um3, axial_scale " << s.axial_scale << "}";
}

std::string to_string(const DividingCubesSettings& s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

}  // namespace pinhole::processing
