#pragma once

// Per-object levels (docs/measurement.md, "Per-object level"): the level is
// B + (C_interior + C_steps) / 2 for the whole channel, but the rim's step
// contrast is also read per object, from the edges of its own rim: each
// object's level is moved by (C_object - C_all) / 4, both at the step pass's
// attribution level, and its volume and area follow to first order (dV/diso,
// dA/diso summed per patch). The interior's contrast stays the channel's: its
// noise is not what the object's rim noise moves.

#include <vector>

#include "measure/slice_record.hpp"
#include "threshold/step_contrast.hpp"

namespace pinhole::processing::mc {

class ObjectLevels {
 public:
  // From the step pass's components (their sums at the attribution level),
  // each anchored in the sample slice it was found in (grid index
  // slice * stride); nullopt when no contrast comes of them all.
  static std::optional<ObjectLevels> from_components(std::vector<threshold::ComponentSteps> components,
                                                     int auto_iso_stride, SliceTable& slices);

  // The level shift of an object with these step sums (0 when its own
  // contrast is unknown or more than an eighth off the channel's: beyond the
  // step pass's window, and beyond a first-order correction).
  double shift(const threshold::StepSums& sums) const;

 private:
  explicit ObjectLevels(double steps_all) : steps_all_(steps_all) {}
  double steps_all_;  // C_all: the contrast of every attributed edge together
};

// Each of slice k's step anchors to the label its pixel has in `labels` (an
// anchor the final level leaves out belongs to no object).
void anchor_step_labels(SliceRecord& rec, const SliceLabels& labels, int width);

}  // namespace pinhole::processing::mc
