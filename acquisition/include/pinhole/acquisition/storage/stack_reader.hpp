#pragma once
// Opens z-stacks written by pinhole, tifffile (OME or ImageJ), ImageJ, or any
// plain multi-page grey-scale TIFF, and reads them one plane at a time.
//
// Every problem with the file is a TiffError whose message names the file and
// what is wrong. Not thread-safe: one reader per thread.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/storage/channel_metadata.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

enum class StackKind { Ome, ImageJ, Plain };
std::string_view to_string(StackKind kind);

// Each axis is known only if the file says so in physical units; a CLI asks
// for --voxel-um when complete() is false.
struct VoxelSizeUm {
  std::optional<double> x;
  std::optional<double> y;
  std::optional<double> z;
  bool complete() const { return x && y && z; }
};

struct StackInfo {
  std::filesystem::path path;
  StackKind kind = StackKind::Plain;
  std::uint32_t size_x = 0;
  std::uint32_t size_y = 0;
  int size_z = 0;
  int size_c = 0;
  drivers::PixelFormat format = drivers::PixelFormat::Mono8;
  VoxelSizeUm voxel_um;
  std::vector<std::string> channel_names;  // size_c entries; "" where the file names none
  // Stage position of each plane, index [c * size_z + z]; from OME Plane/@PositionZ.
  std::vector<std::optional<double>> position_z_um;
  bool bigtiff = false;
  // pinhole's own annotation says the scan stopped before the stack was complete.
  bool marked_incomplete = false;
  // Per channel (size_c entries; OME-TIFF only, empty elsewhere): the
  // measurement settings pinhole recorded (nullopt: none), and the optics.
  std::vector<std::optional<KeyValues>> recorded_measurement;
  std::vector<ChannelOptics> optics;

  std::optional<double> plane_position_z_um(int c, int z) const;
};

class StackReader {
 public:
  explicit StackReader(const std::filesystem::path& path);  // TiffError on any bad file
  ~StackReader();
  StackReader(StackReader&&) noexcept;
  StackReader& operator=(StackReader&&) noexcept;

  const StackInfo& info() const;

  // One plane: width/height/format from info(), pixels tightly packed in host
  // byte order, meta.channel/channel_index/grid_index set, z_readback_um and
  // z_commanded_um set to the file's position (0 when it has none).
  // std::out_of_range for a bad (c, z); TiffError if the plane cannot be decoded.
  drivers::Frame read_plane(int c, int z);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace pinhole::acquisition
