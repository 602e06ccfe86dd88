#pragma once
// The corrections a chondron plan (or `pinhole measure --unmix/--bleach-passes`)
// applies to its two channels before they are measured, in this order:
//  1. spectral unmixing with the calibrated bleed-through matrix
//     (processing/spectral_unmixing.hpp): each channel then holds one dye;
//  2. bleach normalisation of each channel on its own
//     (processing/bleach_normalisation.hpp): every plane rescaled to the
//     channel's first frame, the rate estimated from the interleaved passes.
// Unmixing comes first because a channel holding two dyes would mix their two
// bleaching rates; bleaching does not change the mixing, since a dye fades
// alike in both channels' frames of one z (taken one after the other).

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/plan/mixing_matrix_file.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/drivers/frame.hpp"
#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::acquisition {

struct ChannelPairCorrection {
  std::optional<MixingMatrixFile> unmixing;
  bool bleach_normalisation = false;
};

// Per plane of the merged grid: the channel's frame number (acquisition
// order) and pass.
struct AcquisitionOrder {
  std::vector<int> frame;
  std::vector<int> pass;
};
// The order `passes` visits `slices` planes (one channel).
AcquisitionOrder acquisition_order(const PassPlan& passes, int slices);

// Corrects channels a and b (named `names`, in grid order) in place and
// returns what was done for the report: the matrix and dark levels used, and
// each channel's bleaching estimate. std::invalid_argument when the matrix does
// not name both channels or a correction cannot be made (the message says why).
nlohmann::json correct_channel_pair(processing::ChannelStack& a, processing::ChannelStack& b,
                                    const std::array<std::string, 2>& names,
                                    const ChannelPairCorrection& correction,
                                    const std::array<AcquisitionOrder, 2>& order);

// A channel's planes (grid order, all of one size and format) as a stack, and back.
processing::ChannelStack channel_stack_of(const std::vector<const drivers::Frame*>& planes);
void store_plane(const processing::ChannelStack& stack, int z, drivers::Frame& plane);

}  // namespace pinhole::acquisition
