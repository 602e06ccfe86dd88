#pragma once
// What a stack will hold, fixed before the first frame: the writer checks every
// frame against it and writes it into the OME-XML.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/storage/channel_metadata.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

struct StackChannel {
  std::string name;        // channel name from the plan (OME Channel/@Name)
  std::string fluor;       // dye name (OME Channel/@Fluor); empty = not written
  std::optional<double> excitation_nm;
  std::optional<double> emission_nm;
  // The settings the scan measured this channel with (recorded_settings.hpp),
  // kept in the stack for re-measuring; empty = not measured.
  KeyValues measurement = {};
};

struct StackLayout {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  drivers::PixelFormat format = drivers::PixelFormat::Mono8;
  int size_z = 0;           // planes per channel in the merged z grid
  int size_c = 0;           // == channels.size()
  double pixel_x_um = 0.0;  // physical pixel size; must be > 0
  double pixel_y_um = 0.0;
  double step_z_um = 0.0;   // grid spacing; must be > 0
  std::vector<StackChannel> channels;
  std::string image_name;
  std::optional<std::string> acquisition_date;  // ISO 8601, e.g. 2024-05-01T12:00:00
  std::optional<std::string> description;

  std::uint64_t bytes_per_plane() const {
    return std::uint64_t{width} * height * drivers::bytes_per_pixel(format);
  }
  int plane_count() const { return size_z * size_c; }
};

// Throws std::invalid_argument naming the first inconsistent field.
void validate(const StackLayout& layout);

}  // namespace pinhole::acquisition
