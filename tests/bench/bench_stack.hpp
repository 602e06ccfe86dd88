#pragma once
// A z-stack held in memory for the benchmarks. It is read once from a TIFF
// that tests/bench/CMakeLists.txt renders with `pinhole simulate` and caches in
// the build directory, so no timing includes rendering or file reading.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::bench {

struct BenchStack {
  std::string name;
  processing::Grid grid;
  int bits = 8;
  double z_step_um = 0;                     // from the file's voxel size
  std::vector<double> z_um;                 // per plane: the file's stage read-back
  std::vector<std::vector<std::uint8_t>> planes;  // tightly packed, native endian

  processing::SliceView view(int k) const;
  std::uint64_t voxels() const;
  std::size_t bytes() const;
};

// Reads every plane of channel 0.
BenchStack load_stack(const std::filesystem::path& path);

// The stack `name` (e.g. "bead-140") from the benchmark data directory, read
// on first use and kept for the life of the process.
const BenchStack& cached_stack(const std::string& name);
std::filesystem::path stack_path(const std::string& name);

// Half-maximum iso of the raw stack (processing::estimate_iso), the level
// every tool of a comparison is given.
double half_max_iso(const BenchStack& stack);

// How a measurement is handed its slices: copied by push(), or shared with
// it (push() with an owner; the stack outlives the measurement).
enum class Intake { Copy, Shared };

// Pushes slice k of the stack into m, as intake says.
void push_slice(processing::StreamingMeasurer& m, const BenchStack& stack, int k, Intake intake);

// One complete measurement: construct (with `store` for the slices an auto
// iso holds, processing/slice_store.hpp), push every slice (in `order` of
// grid indices, or 0..depth-1 when empty), result().
processing::MeasurementResult measure(const BenchStack& stack,
                                      const processing::MeasureSettings& settings,
                                      const std::vector<int>& order = {},
                                      Intake intake = Intake::Copy,
                                      std::unique_ptr<processing::SliceStore> store = nullptr);

// Grid indices in the order a dual-pass scan delivers them: 0, 2, 4, ..., then 1, 3, 5, ...
std::vector<int> dual_pass_order(int depth);

}  // namespace pinhole::bench
