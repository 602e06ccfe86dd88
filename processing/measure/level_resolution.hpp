#pragma once

// The iso-level: given, or, for an auto iso, resolved from the sample slices
// (every auto_iso_stride-th, all by default) once they are all present, so
// that it is the same for every arrival order (correctness over latency:
// slices are held until then). With gaussian-3d and the blur known, the
// contrast is the mean of the interior's and the rim's (the steps across the
// level, threshold/step_contrast.hpp), and each object's own level follows
// from its rim (object_levels.hpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "measure/blur_correction.hpp"
#include "measure/clip_offset.hpp"
#include "measure/live_smoothing.hpp"
#include "measure/object_levels.hpp"
#include "measure/prefilter_3d.hpp"
#include "measure/slice_intake.hpp"
#include "measure/slice_record.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::processing::mc {

class LevelResolution {
 public:
  LevelResolution(const SliceTable& slices, const MeasureSettings& settings)
      : slices_(slices), settings_(settings), iso_(settings.iso) {}

  const std::optional<double>& iso() const { return iso_; }
  bool known() const { return iso_.has_value(); }
  // Slices the auto iso is estimated from: grid indices 0, stride, 2 stride, ...
  int samples_total() const;
  bool is_sample(int k) const { return k % settings_.auto_iso_stride == 0; }
  // A sample slice has arrived: its histogram counted as it comes, so the
  // resolving push reads each sample slice once, not twice. True when it was
  // the last one.
  bool sample_arrived(const SliceView& samples);

  // The auto iso's plateau and background neighbourhoods reach this many
  // sample slices up and down: at least 1.5 axial blur sigmas (the PSF's,
  // when known; the raw data the estimate sees carry no prefilter), at least 1.
  int plateau_reach_z() const;
  int plateau_reach_z(double spacing) const;

  struct Outcome {
    std::optional<Roughness> roughness;        // the noise's area term (blur correction)
    std::optional<ObjectLevels> object_levels; // per-object levels
    std::optional<ClipOffset> clip;            // objects clip: where their surfaces lie
  };
  // Resolves the auto iso, every sample slice present. An invalid estimate
  // (no contrast) still gives a level: above the data, so the result is an
  // empty, flagged one. live: the live smoothing (on or not).
  Outcome resolve(SliceIntake& intake, LiveSmoothing& live, Prefilter3D& prefilter, SliceTable& slices,
                  const std::optional<std::array<double, 3>>& blur_variance);

  // The level's part of a result: the iso, its contrasts and its warnings.
  void report(MeasurementResult& res, int received, double data_min, double data_max) const;

 private:
  std::optional<double> rim_contrast(double c0, std::vector<threshold::ComponentSteps>* components,
                                     SliceIntake& intake, LiveSmoothing& live, Prefilter3D& prefilter,
                                     const std::array<double, 3>& blur_variance) const;
  void step_pass_over_samples(filters::SliceSmoother& sm, threshold::StepAccumulator& acc, SliceIntake& intake,
                              const Prefilter3D& prefilter) const;
  Roughness roughness(double contrast, const std::array<double, 3>& blur_variance) const;
  std::optional<ClipOffset> clipped_level(SliceIntake& intake, const std::array<double, 3>& blur_variance);

  const SliceTable& slices_;
  const MeasureSettings& settings_;
  std::optional<double> iso_;
  std::optional<IsoEstimate> estimate_;
  int samples_received_ = 0;
  std::vector<std::uint64_t> sample_histogram_;  // of the sample slices so far
  std::optional<double> step_contrast_;  // the rim's contrast, when it was used
  double contrast_interior_ = 0;         // the interior's (gaussian-3d only)
  std::string clip_note_;                // objects clip: what the level did about it
};

}  // namespace pinhole::processing::mc
