// libFuzzer: the streaming measurer's slice input. The first bytes pick the
// grid (up to 12 x 12 x 6), bit depth, iso, modes and prefilter; the rest are
// slices pushed in an order, with z values, that the input also picks (so
// duplicates, gaps and non-increasing z are tried). Refusals must be
// std::invalid_argument / std::logic_error; results must be finite.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "pinhole/processing/streaming_measurer.hpp"

namespace {
struct Input {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pinhole::processing;
  Input in{data, size};
  Grid grid;
  grid.width = 1 + in.byte() % 12;
  grid.height = 1 + in.byte() % 12;
  grid.depth = 1 + in.byte() % 6;
  grid.pixel_x_um = 0.05 + in.byte() / 64.0;
  grid.pixel_y_um = 0.05 + in.byte() / 64.0;
  const int bits = in.byte() % 2 ? 16 : 8;
  MeasureSettings settings;
  const std::uint8_t iso = in.byte();
  if (iso != 0) settings.iso = iso * (bits == 16 ? 257.0 : 1.0) - 0.5;
  const std::uint8_t modes = in.byte();
  settings.vertices = modes & 1 ? VertexMode::Midpoint : VertexMode::Exact;
  settings.ambiguity = static_cast<AmbiguityMode>((modes >> 1) % 3);
  settings.prefilter = static_cast<Prefilter>((modes >> 3) % 3);
  settings.keep_mesh = modes & 0x40;
  settings.min_object_um3 = in.byte() / 16.0;
  std::unique_ptr<StreamingMeasurer> m;
  try {
    m = std::make_unique<StreamingMeasurer>(grid, settings);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::size_t plane = std::size_t(grid.width) * grid.height * (bits / 8);
  std::vector<std::uint8_t> pixels(plane);
  while (in.n > 0) {
    const int index = static_cast<int>(in.byte() % (grid.depth + 1)) - (in.byte() % 8 == 0 ? 1 : 0);
    const double z = index * 0.5 + (in.byte() % 16 == 0 ? -1.0 : 0.0);
    for (auto& b : pixels) b = in.byte();
    SliceView view{grid.width, grid.height, bits, pixels.data(), 0};
    try {
      m->push(index, z, view);
    } catch (const std::invalid_argument&) {
    }
    const MeasurementResult live = m->snapshot();
    for (const auto& o : live.objects) {
      if (!std::isfinite(o.volume_um3) || !std::isfinite(o.area_um2)) __builtin_trap();
    }
  }
  if (m->complete()) {
    const MeasurementResult r = m->result();
    for (const auto& o : r.objects) {
      if (!std::isfinite(o.volume_um3) || !std::isfinite(o.area_um2) || o.area_um2 < 0) __builtin_trap();
    }
    if (settings.keep_mesh) (void)m->mesh();
  } else {
    try {
      (void)m->result();
      __builtin_trap();  // result() before complete() must refuse
    } catch (const std::logic_error&) {
    }
  }
  return 0;
}
