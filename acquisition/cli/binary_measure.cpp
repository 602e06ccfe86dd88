#include "binary_measure.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "commands.hpp"

namespace pinhole::cli {

namespace {

// The values a mask may have: at most two, one of them 0 when there are two.
class MaskCheck {
 public:
  void check(const drivers::Frame& plane, int z) {
    const bool wide = plane.format == drivers::PixelFormat::Mono16;
    const std::size_t n = std::size_t{plane.width} * plane.height;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v = 0;
      if (wide) {
        std::uint16_t w = 0;
        std::memcpy(&w, plane.pixels.data() + 2 * i, 2);
        v = w;
      } else {
        v = plane.pixels[i];
      }
      if (count_ > 0 && (v == values_[0] || (count_ > 1 && v == values_[1]))) continue;
      if (count_ == 2 || (count_ == 1 && v != 0 && values_[0] != 0)) {
        const std::string seen =
            count_ == 2 ? std::to_string(values_[0]) + " and " + std::to_string(values_[1])
                        : std::to_string(values_[0]);
        throw std::invalid_argument(
            "not a binary mask: plane " + std::to_string(z) + " has value " + std::to_string(v) +
            " at x " + std::to_string(i % plane.width) + ", y " + std::to_string(i / plane.width) +
            " besides " + seen +
            " (a mask has 0 and one other value); pass --iso LEVEL to measure the voxels >= LEVEL");
      }
      values_[count_++] = v;
    }
  }

 private:
  std::uint32_t values_[2] = {0, 0};
  int count_ = 0;
};

nlohmann::json object_json(const processing::BinaryObject& o) {
  return {{"id", o.id},
          {"voxels", o.voxels},
          {"volume_um3", o.volume_um3},
          {"area_um2", o.area_um2},
          {"centroid_um", o.centroid_um},
          {"bbox_min_um", o.bbox_min_um},
          {"bbox_max_um", o.bbox_max_um},
          {"touches_border", o.touches_border}};
}

}  // namespace

std::optional<processing::BinaryAreaMethod> binary_method(std::string_view method) {
  if (method == "binary-crofton") return processing::BinaryAreaMethod::Crofton;
  if (method == "binary-faces") return processing::BinaryAreaMethod::ExposedFaces;
  return std::nullopt;
}

int measure_binary(acquisition::StackReader& reader, int channel,
                   const BinaryMeasureOptions& options) {
  const acquisition::StackInfo& info = reader.info();
  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                              info.size_z, options.voxel_um[0], options.voxel_um[1]};
  processing::BinaryMeasureSettings settings;
  settings.level = options.level.value_or(1);
  settings.method = options.method;
  settings.min_object_um3 = options.min_object_um3;
  processing::BinaryMeasurer measurer(grid, options.voxel_um[2], settings);
  MaskCheck mask;
  for (int z = 0; z < info.size_z; ++z) {
    const drivers::Frame plane = reader.read_plane(channel, z);
    if (!options.level) mask.check(plane, z);
    measurer.push(
        z, processing::SliceView{static_cast<int>(plane.width), static_cast<int>(plane.height),
                                 plane.format == drivers::PixelFormat::Mono16 ? 16 : 8,
                                 plane.pixels.data(), 0});
  }
  const processing::BinaryMeasurement r = measurer.result();
  const std::string method =
      options.method == processing::BinaryAreaMethod::Crofton ? "binary-crofton" : "binary-faces";
  if (options.json) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : r.objects) objects.push_back(object_json(o));
    const nlohmann::json report{{"schema", "pinhole.binary-measure/1"},
                                {"stack", info.path.string()},
                                {"channel", channel},
                                {"voxel_um", options.voxel_um},
                                {"method", method},
                                {"level", settings.level},
                                {"connectivity", 26},
                                {"small_objects", r.small_objects},
                                {"objects", objects}};
    std::printf("%s\n", report.dump(2).c_str());
    return kExitOk;
  }
  std::printf("stack %s: %ux%ux%d, voxel %.4f x %.4f x %.4f um, channel %d, %s, in: value >= %g\n",
              info.path.c_str(), info.size_x, info.size_y, info.size_z, options.voxel_um[0],
              options.voxel_um[1], options.voxel_um[2], channel, method.c_str(), settings.level);
  if (r.objects.empty()) std::printf("no objects found\n");
  if (!r.objects.empty()) {
    std::printf("%-4s %12s %12s %12s %28s\n", "obj", "voxels", "volume_um3", "area_um2",
                "centroid_um");
  }
  for (const auto& o : r.objects) {
    std::printf("%-4d %12llu %12.2f %12.2f %9.3f %9.3f %9.3f%s\n", o.id,
                static_cast<unsigned long long>(o.voxels), o.volume_um3, o.area_um2,
                o.centroid_um[0], o.centroid_um[1], o.centroid_um[2],
                o.touches_border ? "  (touches border)" : "");
  }
  if (r.small_objects) std::printf("%d smaller objects not listed\n", r.small_objects);
  return kExitOk;
}

}  // namespace pinhole::cli
