#pragma once
// A z-stack as an ImageJ hyperstack TIFF, which ImageJ's own reader (no
// Bio-Formats, as Debian's imagej package) opens with its x, y and z
// calibration and its channels apart: planes channel fastest, then z
// (ImageJ's order); the first IFD's ImageDescription gives images, channels,
// slices, hyperstack, unit and spacing; X/YResolution are pixels per µm. An
// OME-TIFF keeps its OME-XML there instead, which only Bio-Formats reads.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

struct ImageJStack {
  std::uint32_t width = 0, height = 0;
  int channels = 1, slices = 1;
  drivers::PixelFormat format = drivers::PixelFormat::Mono8;
  std::array<double, 3> voxel_um{};  // x, y, z (the z spacing)
  std::string software;              // the Software tag
};

// ImageJ reads classic TIFF only: a stack above 4 GiB is refused (TiffError).
inline constexpr std::uint64_t kImageJTiffLimitBytes = std::uint64_t(4) << 30;

// `plane(c, z)` gives each plane (width x height of `format`). Throws TiffError.
void write_imagej_hyperstack(const std::filesystem::path& out, const ImageJStack& stack,
                             const std::function<drivers::Frame(int c, int z)>& plane);

}  // namespace pinhole::acquisition
