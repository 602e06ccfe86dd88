#include "bench_stack.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::bench {

processing::SliceView BenchStack::view(int k) const {
  return processing::SliceView{grid.width, grid.height, bits, planes[k].data(), 0};
}

std::uint64_t BenchStack::voxels() const {
  return std::uint64_t(grid.width) * grid.height * grid.depth;
}

std::size_t BenchStack::bytes() const {
  std::size_t total = 0;
  for (const auto& p : planes) total += p.size();
  return total;
}

BenchStack load_stack(const std::filesystem::path& path) {
  acquisition::StackReader reader(path);
  const acquisition::StackInfo& info = reader.info();
  if (!info.voxel_um.complete()) throw std::runtime_error(path.string() + ": no voxel size");
  BenchStack s;
  s.name = path.filename().string();
  s.grid = processing::Grid{int(info.size_x), int(info.size_y), info.size_z, *info.voxel_um.x,
                            *info.voxel_um.y};
  s.bits = info.format == drivers::PixelFormat::Mono16 ? 16 : 8;
  s.z_step_um = *info.voxel_um.z;
  for (int z = 0; z < info.size_z; ++z) {
    drivers::Frame plane = reader.read_plane(0, z);
    s.planes.push_back(std::move(plane.pixels));
    s.z_um.push_back(info.plane_position_z_um(0, z).value_or(z * s.z_step_um));
  }
  return s;
}

std::filesystem::path stack_path(const std::string& name) {
  return std::filesystem::path(PINHOLE_BENCH_DATA) / (name + ".ome.tif");
}

const BenchStack& cached_stack(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<BenchStack>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<BenchStack>(load_stack(stack_path(name)));
  return *slot;
}

double half_max_iso(const BenchStack& stack) {
  std::vector<processing::SliceView> views;
  for (int k = 0; k < stack.grid.depth; ++k) views.push_back(stack.view(k));
  const processing::IsoEstimate e = processing::estimate_iso(views);
  if (!e.valid) throw std::runtime_error(stack.name + ": no iso: " + e.note);
  return e.iso;
}

void push_slice(processing::StreamingMeasurer& m, const BenchStack& stack, int k, Intake intake) {
  const processing::SliceView view = stack.view(k);
  if (intake == Intake::Copy) {
    m.push(k, stack.z_um[k], view);
  } else {
    // The stack owns the pixels and outlives m: an owner that frees nothing.
    m.push(k, stack.z_um[k], view, std::shared_ptr<const void>(view.data, [](const void*) {}));
  }
}

processing::MeasurementResult measure(const BenchStack& stack,
                                      const processing::MeasureSettings& settings,
                                      const std::vector<int>& order, Intake intake,
                                      std::unique_ptr<processing::SliceStore> store) {
  // One program's workers for all its measurements, as a program measuring
  // stack after stack keeps them (measure_workers.hpp).
  static const auto workers = std::make_shared<processing::MeasureWorkers>();
  processing::StreamingMeasurer m(stack.grid, settings, std::move(store), workers);
  if (order.empty()) {
    for (int k = 0; k < stack.grid.depth; ++k) push_slice(m, stack, k, intake);
  } else {
    for (int k : order) push_slice(m, stack, k, intake);
  }
  return m.result();
}

std::vector<int> dual_pass_order(int depth) {
  std::vector<int> order;
  for (int first : {0, 1}) {
    for (int k = first; k < depth; k += 2) order.push_back(k);
  }
  return order;
}

}  // namespace pinhole::bench
