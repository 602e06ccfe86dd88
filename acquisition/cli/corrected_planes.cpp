#include "corrected_planes.hpp"

#include "bad_input.hpp"
#include "pinhole/acquisition/engine/channel_pair_correction.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/processing/bleach_normalisation.hpp"

namespace pinhole::cli {

namespace {

processing::ChannelStack read_channel(acquisition::StackReader& reader, int c) {
  std::vector<drivers::Frame> planes;
  for (int z = 0; z < reader.info().size_z; ++z) planes.push_back(reader.read_plane(c, z));
  std::vector<const drivers::Frame*> pointers;
  for (const auto& p : planes) pointers.push_back(&p);
  return acquisition::channel_stack_of(pointers);
}

int named_channel(const acquisition::StackInfo& info, const std::string& name,
                  const std::string& matrix) {
  for (int c = 0; c < info.size_c; ++c)
    if (info.channel_names[static_cast<std::size_t>(c)] == name) return c;
  std::string names;
  for (int c = 0; c < info.size_c; ++c)
    names += (c ? ", " : "") + info.channel_names[static_cast<std::size_t>(c)];
  throw BadInput("--unmix " + matrix + ": the matrix names channel " + name + ", which " +
                 info.path.string() + " does not have (its channels: " + names + ")");
}

}  // namespace

std::shared_ptr<const CorrectedPlanes> CorrectedPlanes::make(acquisition::StackReader& reader,
                                                             int channel,
                                                             const std::string& unmix_file,
                                                             int bleach_passes) {
  if (unmix_file.empty() && bleach_passes <= 0) return nullptr;
  const acquisition::StackInfo& info = reader.info();
  if (bleach_passes == 1 || bleach_passes > info.size_z) {
    throw BadInput("--bleach-passes " + std::to_string(bleach_passes) +
                   ": must be 2 or more (and at most the " + std::to_string(info.size_z) +
                   " planes): the rate comes from the interleaved passes");
  }
  acquisition::PassPlan passes;
  passes.count = std::max(1, bleach_passes);
  const acquisition::AcquisitionOrder order = acquisition::acquisition_order(passes, info.size_z);
  auto out = std::make_shared<CorrectedPlanes>();
  out->template_ = reader.read_plane(channel, 0);
  try {
    if (!unmix_file.empty()) {
      acquisition::ChannelPairCorrection correction;
      try {
        correction.unmixing = acquisition::load_mixing_matrix(unmix_file);
      } catch (const drivers::ConfigError& e) {
        throw BadInput(std::string("--unmix ") + e.what());
      }
      correction.bleach_normalisation = bleach_passes >= 2;
      const auto& names = correction.unmixing->channels;
      const int a = named_channel(info, names[0], unmix_file),
                b = named_channel(info, names[1], unmix_file);
      if (channel != a && channel != b) {
        throw BadInput("--unmix " + unmix_file + ": the matrix is for channels " + names[0] +
                       " and " + names[1] + ", not for the measured channel " +
                       info.channel_names[static_cast<std::size_t>(channel)]);
      }
      processing::ChannelStack sa = read_channel(reader, a), sb = read_channel(reader, b);
      out->record_ = acquisition::correct_channel_pair(sa, sb, names, correction, {order, order});
      out->stack_ = std::move(channel == a ? sa : sb);
    } else {
      out->stack_ = read_channel(reader, channel);
      const processing::BleachEstimate e =
          processing::estimate_bleaching(out->stack_, order.frame, order.pass);
      processing::normalise_bleaching(out->stack_, order.frame, e);
      out->record_["bleach_normalisation"][info.channel_names[static_cast<std::size_t>(channel)]] =
          {{"rate_per_frame", e.rate_per_frame},   {"pass_ratio", e.pass_ratio},
           {"frames_per_pass", e.frames_per_pass}, {"background", e.background},
           {"planes_used", e.planes_used},         {"plane_ratio_sd", e.plane_ratio_sd}};
    }
  } catch (const std::invalid_argument& e) {
    throw BadInput(info.path.string() + ": " + e.what());
  }
  return out;
}

drivers::Frame CorrectedPlanes::read(int z) const {
  drivers::Frame plane = template_;
  plane.meta.grid_index = z;
  acquisition::store_plane(stack_, z, plane);
  return plane;
}

}  // namespace pinhole::cli
