// Embedding pinhole's measurer: a z-stack of a blurred ball made here (a
// camera's planes in a real program), pushed slice by slice into a
// StreamingMeasurer, its object printed beside the ball's true volume and area.
//   measure_stack [RADIUS_UM]          (default 2.5)
// Built against the installed library: examples/CMakeLists.txt
// (find_package(pinhole)) or `pkg-config --cflags --libs pinhole-processing`.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <pinhole/processing.hpp>
#include <vector>

namespace {

// One plane of a ball of radius r (um) centred in a 64 x 64 x 48 grid of
// 0.1 x 0.1 x 0.2 um voxels; its edge a linear ramp 1.5 voxels wide.
std::vector<std::uint8_t> ball_plane(int z, double r, const pinhole::processing::Grid& grid,
                                     double z_step_um) {
  std::vector<std::uint8_t> plane(std::size_t(grid.width) * std::size_t(grid.height));
  const double cx = grid.width * grid.pixel_x_um / 2, cy = grid.height * grid.pixel_y_um / 2;
  const double cz = grid.depth * z_step_um / 2;
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const double d =
          std::hypot(x * grid.pixel_x_um - cx, y * grid.pixel_y_um - cy, z * z_step_um - cz);
      const double inside = std::clamp((r - d) / (1.5 * grid.pixel_x_um) + 0.5, 0.0, 1.0);
      plane[std::size_t(y) * std::size_t(grid.width) + std::size_t(x)] =
          static_cast<std::uint8_t>(std::lround(10 + 200 * inside));
    }
  }
  return plane;
}

}  // namespace

int main(int argc, char** argv) {
  namespace pp = pinhole::processing;
  const double radius_um = argc > 1 ? std::atof(argv[1]) : 2.5;
  if (!(radius_um > 0.3 && radius_um < 3.0)) {
    std::fprintf(stderr, "measure_stack: RADIUS_UM must be between 0.3 and 3 (got %s)\n", argv[1]);
    return 2;
  }
  const pp::Grid grid{64, 64, 48, 0.1, 0.1};
  const double z_step_um = 0.2;
  // The raw surface at a given level: without a prefilter or blur there is no bias to correct.
  pp::MeasureSettings settings;
  settings.prefilter = pp::Prefilter::None;
  settings.iso = 110.0;  // half-way between background (10) and the ball (210)
  try {
    pp::StreamingMeasurer measurer(grid, settings);
    for (int z = 0; z < grid.depth; ++z) {
      const std::vector<std::uint8_t> plane = ball_plane(z, radius_um, grid, z_step_um);
      measurer.push(z, z * z_step_um, pp::SliceView{grid.width, grid.height, 8, plane.data(), 0});
    }
    const pp::MeasurementResult result = measurer.result();
    const double true_volume = 4.0 / 3.0 * std::numbers::pi * std::pow(radius_um, 3);
    const double true_area = 4.0 * std::numbers::pi * radius_um * radius_um;
    std::printf("objects %zu, iso %g\n", result.objects.size(), result.iso);
    for (const pp::ObjectMeasurement& o : result.objects) {
      std::printf(
          "object %d: volume %.3f um3 (true %.3f, %+.2f %%), area %.3f um2 (true %.3f, %+.2f %%)\n",
          o.id, o.volume_um3, true_volume, 100 * (o.volume_um3 / true_volume - 1), o.area_um2,
          true_area, 100 * (o.area_um2 / true_area - 1));
    }
    return result.objects.size() == 1 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "measure_stack: %s\n", e.what());
    return 1;
  }
}
