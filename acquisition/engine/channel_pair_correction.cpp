#include "pinhole/acquisition/engine/channel_pair_correction.hpp"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

#include "pinhole/processing/bleach_normalisation.hpp"
#include "pinhole/processing/spectral_unmixing.hpp"

namespace pinhole::acquisition {

using nlohmann::json;

AcquisitionOrder acquisition_order(const PassPlan& passes, int slices) {
  AcquisitionOrder order;
  order.frame.assign(static_cast<std::size_t>(slices), 0);
  order.pass.assign(static_cast<std::size_t>(slices), 0);
  int f = 0;
  for (int p = 0; p < passes.count; ++p) {
    for (const int g : passes.grid_indices(p, slices)) {
      order.frame[static_cast<std::size_t>(g)] = f++;
      order.pass[static_cast<std::size_t>(g)] = p;
    }
  }
  return order;
}

json correct_channel_pair(processing::ChannelStack& a, processing::ChannelStack& b,
                          const std::array<std::string, 2>& names,
                          const ChannelPairCorrection& correction,
                          const std::array<AcquisitionOrder, 2>& order) {
  json record = json::object();
  if (correction.unmixing) {
    const MixingMatrixFile& file = *correction.unmixing;
    const int ia = file.channel_index(names[0]), ib = file.channel_index(names[1]);
    if (ia < 0 || ib < 0) {
      throw std::invalid_argument(fmt::format(
          "{}: the matrix is for channels {} and {}, not {} and {}", file.source.string(),
          file.channels[0], file.channels[1], names[0], names[1]));
    }
    // The matrix in the order (a, b).
    processing::MixingMatrix m;
    const int idx[2] = {ia, ib};
    for (int c = 0; c < 2; ++c)
      for (int d = 0; d < 2; ++d) m.m[c][d] = file.matrix.m[idx[c]][idx[d]];
    const std::array<double, 2> background{processing::background_level(a),
                                           processing::background_level(b)};
    processing::unmix_channels(a, b, m, background);
    record["unmixing"] = {{"matrix_file", file.source.string()},
                          {"channels", names},
                          {"mixing", {{m.m[0][0], m.m[0][1]}, {m.m[1][0], m.m[1][1]}}},
                          {"condition_number", m.condition_number()},
                          {"background", background}};
  }
  if (correction.bleach_normalisation) {
    json bleach = json::object();
    processing::ChannelStack* stacks[2] = {&a, &b};
    for (int c = 0; c < 2; ++c) {
      const auto& o = order[static_cast<std::size_t>(c)];
      const processing::BleachEstimate e =
          processing::estimate_bleaching(*stacks[c], o.frame, o.pass);
      processing::normalise_bleaching(*stacks[c], o.frame, e);
      bleach[names[static_cast<std::size_t>(c)]] = {
          {"rate_per_frame", e.rate_per_frame},   {"pass_ratio", e.pass_ratio},
          {"frames_per_pass", e.frames_per_pass}, {"background", e.background},
          {"planes_used", e.planes_used},         {"voxels_used", e.voxels_used},
          {"plane_ratio_sd", e.plane_ratio_sd}};
    }
    record["bleach_normalisation"] = bleach;
  }
  return record;
}

processing::ChannelStack channel_stack_of(const std::vector<const drivers::Frame*>& planes) {
  processing::ChannelStack stack;
  if (planes.empty()) return stack;
  const drivers::Frame& first = *planes.front();
  stack.width = static_cast<int>(first.width);
  stack.height = static_cast<int>(first.height);
  const bool wide = first.format == drivers::PixelFormat::Mono16;
  stack.max_value = wide ? 65535 : 255;
  stack.planes.reserve(planes.size());
  for (const drivers::Frame* f : planes) {
    if (f->width != first.width || f->height != first.height || f->format != first.format ||
        f->pixels.size() != stack.plane_pixels() * (wide ? 2 : 1)) {
      throw std::invalid_argument("the channel's planes differ in size or pixel format");
    }
    std::vector<std::uint16_t> values(stack.plane_pixels());
    if (wide) {
      std::memcpy(values.data(), f->pixels.data(), values.size() * 2);
    } else {
      for (std::size_t i = 0; i < values.size(); ++i) values[i] = f->pixels[i];
    }
    stack.planes.push_back(std::move(values));
  }
  return stack;
}

void store_plane(const processing::ChannelStack& stack, int z, drivers::Frame& plane) {
  const auto& values = stack.planes.at(static_cast<std::size_t>(z));
  if (plane.format == drivers::PixelFormat::Mono16) {
    plane.pixels.resize(values.size() * 2);
    std::memcpy(plane.pixels.data(), values.data(), values.size() * 2);
  } else {
    plane.pixels.resize(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
      plane.pixels[i] = static_cast<std::uint8_t>(values[i]);
  }
}

}  // namespace pinhole::acquisition
