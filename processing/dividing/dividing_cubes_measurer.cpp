#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "dividing/object_results.hpp"
#include "dividing/slab_sweep.hpp"
#include "pinhole/processing/dividing_cubes.hpp"

namespace pinhole::processing {

namespace {

template <class... Parts>
[[noreturn]] void bad_input(const Parts&... parts) {
  std::ostringstream os;
  os << "dividing cubes: ";
  (os << ... << parts);
  throw std::invalid_argument(os.str());
}

void check(const Grid& grid, const DividingCubesSettings& s) {
  if (grid.width < 2 || grid.height < 2) {
    bad_input("slices must be at least 2 x 2 pixels, a cube spans two samples per axis (got ",
              grid.width, " x ", grid.height, ")");
  }
  if (grid.depth < 2) bad_input("grid depth must be >= 2 slices (got ", grid.depth, ")");
  if (!(grid.pixel_x_um > 0) || !(grid.pixel_y_um > 0) || !std::isfinite(grid.pixel_x_um) ||
      !std::isfinite(grid.pixel_y_um)) {
    bad_input("pixel size must be finite and > 0 (got ", grid.pixel_x_um, " x ", grid.pixel_y_um,
              " um)");
  }
  if (!std::isfinite(s.iso)) bad_input("iso must be finite (got ", s.iso, ")");
  if (s.levels < 0 || s.levels > kMaxDividingLevels) {
    bad_input("levels must be 0..", kMaxDividingLevels, ": the smallest cube is 1 to 1/",
              1 << kMaxDividingLevels, " of a voxel edge (got ", s.levels, ")");
  }
  if (!(s.min_object_um3 >= 0))
    bad_input("min_object_um3 must be >= 0 (got ", s.min_object_um3, ")");
  if (!(s.axial_scale > 0) || !std::isfinite(s.axial_scale)) {
    bad_input("axial_scale must be finite and > 0 (got ", s.axial_scale, ")");
  }
}

dividing::SweepGrid sweep_grid(const Grid& g, const DividingCubesSettings& s) {
  check(g, s);
  return {g.width, g.height, g.depth, g.pixel_x_um, g.pixel_y_um, s.iso, s.levels};
}

}  // namespace

struct DividingCubesMeasurer::Impl {
  Grid grid;
  DividingCubesSettings settings;
  dividing::SlabSweep sweep;
  mutable dividing::SumsForest objects;     // find() compresses paths
  std::vector<std::uint16_t> lower, upper;  // the last slice received, and the one in hand
  double z_lower = 0;                       // scaled by axial_scale
  int received = 0;
  int bits = 0;
  double data_min = 0, data_max = 0;

  Impl(Grid g, DividingCubesSettings s) : grid(g), settings(s), sweep(sweep_grid(g, s)) {}

  void check_slice(int k, double z_um, const SliceView& v) const {
    if (k < 0 || k >= grid.depth) {
      bad_input("slice ", k, " is outside the grid (0..", grid.depth - 1, ")");
    }
    if (k < received) bad_input("slice ", k, " pushed twice");
    if (k != received) {
      bad_input("slice ", k, " pushed out of z order: slices come 0, 1, 2, ... (expected ",
                received, ")");
    }
    if (v.width != grid.width || v.height != grid.height) {
      bad_input("slice ", k, ": ", v.width, " x ", v.height, " pixels in a ", grid.width, " x ",
                grid.height, " grid");
    }
    if (v.bits != 8 && v.bits != 16)
      bad_input("slice ", k, ": bits must be 8 or 16 (got ", v.bits, ")");
    if (bits != 0 && v.bits != bits)
      bad_input("slice ", k, ": ", v.bits, "-bit data in a ", bits, "-bit stack");
    if (!v.data) bad_input("slice ", k, ": no pixel data");
    const std::size_t row_bytes = std::size_t(v.width) * std::size_t(v.bits / 8);
    if (v.row_stride_bytes != 0 && v.row_stride_bytes < row_bytes) {
      bad_input("slice ", k, ": row stride ", v.row_stride_bytes, " < row size ", row_bytes);
    }
    if (!std::isfinite(z_um)) bad_input("slice ", k, ": z must be finite (got ", z_um, ")");
    if (k > 0 && !(z_um * settings.axial_scale > z_lower)) {
      bad_input("slice ", k, ": z ", z_um, " um is not above slice ", k - 1, " (",
                z_lower / settings.axial_scale, " um); z must increase with grid index");
    }
  }

  void copy_samples(const SliceView& v, std::vector<std::uint16_t>& out) {
    const std::size_t w = std::size_t(v.width);
    const std::size_t row_bytes = w * std::size_t(v.bits / 8);
    const std::size_t stride = v.row_stride_bytes ? v.row_stride_bytes : row_bytes;
    out.resize(w * std::size_t(v.height));
    const auto* bytes = static_cast<const unsigned char*>(v.data);
    std::uint16_t lo = 65535, hi = 0;
    for (int y = 0; y < v.height; ++y) {
      const unsigned char* row = bytes + stride * std::size_t(y);
      std::uint16_t* dst = out.data() + w * std::size_t(y);
      if (v.bits == 8) {
        for (std::size_t x = 0; x < w; ++x) dst[x] = row[x];
      } else {
        std::memcpy(dst, row, row_bytes);
      }
      for (std::size_t x = 0; x < w; ++x) {
        lo = std::min(lo, dst[x]);
        hi = std::max(hi, dst[x]);
      }
    }
    if (received == 0) data_min = lo, data_max = hi;
    data_min = std::min(data_min, double(lo));
    data_max = std::max(data_max, double(hi));
  }

  void push(int k, double z_um, const SliceView& v) {
    check_slice(k, z_um, v);
    bits = v.bits;
    copy_samples(v, upper);
    const double z = z_um * settings.axial_scale;
    if (k > 0) sweep.measure(k - 1, lower.data(), upper.data(), z_lower, z, objects);
    lower.swap(upper);
    z_lower = z;
    ++received;
  }

  bool complete() const { return received == grid.depth; }

  MeasurementResult assemble() const {
    MeasurementResult r;
    r.iso = settings.iso;
    r.iso_resolved = true;
    r.slices_received = received;
    r.slabs_measured = std::max(0, received - 1);
    r.slabs_total = grid.depth - 1;
    r.final = complete();
    if (received > 0) {
      r.data_min = data_min;
      r.data_max = data_max;
      std::ostringstream os;
      if (settings.iso > data_max) {
        os << "iso " << settings.iso << " is above the data maximum " << data_max
           << ": no sample is in, nothing to measure";
      } else if (settings.iso <= data_min) {
        os << "iso " << settings.iso << " is at or below the data minimum " << data_min
           << ": every sample is in, the stack is one object cut by the border";
      }
      if (!os.str().empty()) r.warnings.push_back(os.str());
    }
    static const std::vector<int> none;
    const std::vector<int>& open = r.final || received < 2 ? none : sweep.top_objects();
    dividing::list_objects(objects, open, settings.min_object_um3, settings.iso, r);
    return r;
  }
};

DividingCubesMeasurer::DividingCubesMeasurer(Grid grid, DividingCubesSettings settings)
    : impl_(std::make_unique<Impl>(grid, settings)) {}
DividingCubesMeasurer::~DividingCubesMeasurer() = default;
DividingCubesMeasurer::DividingCubesMeasurer(DividingCubesMeasurer&&) noexcept = default;
DividingCubesMeasurer& DividingCubesMeasurer::operator=(DividingCubesMeasurer&&) noexcept = default;

void DividingCubesMeasurer::push(int grid_index, double z_um, const SliceView& slice) {
  impl_->push(grid_index, z_um, slice);
}

bool DividingCubesMeasurer::complete() const {
  return impl_->complete();
}

MeasurementResult DividingCubesMeasurer::snapshot() const {
  return impl_->assemble();
}

MeasurementResult DividingCubesMeasurer::result() const {
  if (!impl_->complete()) {
    throw std::logic_error("dividing cubes: result() before the last slice (" +
                           std::to_string(impl_->received) + " of " +
                           std::to_string(impl_->grid.depth) + " received)");
  }
  return impl_->assemble();
}

const DividingCubesSettings& DividingCubesMeasurer::settings() const {
  return impl_->settings;
}

}  // namespace pinhole::processing
