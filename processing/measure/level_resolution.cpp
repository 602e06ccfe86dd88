#include "measure/level_resolution.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "measure/clipped_rims.hpp"

namespace pinhole::processing::mc {

int LevelResolution::samples_total() const {
  return (slices_.depth() + settings_.auto_iso_stride - 1) / settings_.auto_iso_stride;
}

bool LevelResolution::sample_arrived(const SliceView& samples) {
  ++samples_received_;
  count_samples(samples, sample_histogram_);
  return samples_received_ == samples_total();
}

int LevelResolution::plateau_reach_z() const {
  const int n = samples_total();
  if (n < 2) return 1;
  const int last = (n - 1) * settings_.auto_iso_stride;
  return plateau_reach_z((slices_[last].z_um - slices_[0].z_um) / (n - 1));
}

int LevelResolution::plateau_reach_z(double spacing) const {
  if (!settings_.blur_sigma_um) return 1;
  const double sigma = (*settings_.blur_sigma_um)[2] * settings_.axial_scale;
  return std::clamp(int(std::ceil(1.5 * sigma / spacing - 1e-9)), 1, 8);
}

LevelResolution::Outcome LevelResolution::resolve(SliceIntake& intake, LiveSmoothing& live, Prefilter3D& prefilter,
                                                  SliceTable& slices,
                                                  const std::optional<std::array<double, 3>>& blur_variance) {
  Outcome out;
  const int stride = settings_.auto_iso_stride;
  if (const NeighbourhoodCounts* counts = live.counts(plateau_reach_z())) {
    estimate_ = estimate_iso(sample_histogram_, *counts);
  } else {
    estimate_ = estimate_iso(
        samples_total(), [&](int j) { return intake.held_samples(j * stride); }, plateau_reach_z(),
        &sample_histogram_);
  }
  live.forget_counts();
  sample_histogram_ = {};
  iso_ = estimate_->valid ? estimate_->iso : intake.data_max() + 1.0;
  if (settings_.prefilter != Prefilter::Gaussian3D || !estimate_->valid) return out;
  // The smoothed data are local means: the level between the mean
  // background and the plateau, clipped voxels restored to their mean.
  prefilter.restore_clipped_above(&*estimate_, slices.bits);
  if (live.on()) {
    for (SliceRecord& r : slices.slices) {
      r.clip_deltas = prefilter.clip_deltas(restored_clipped(*estimate_, r.clipped));
      r.clipped = {};
    }
  }
  // With the blur known, the contrast is the mean of the interior's and the
  // rim's (the steps across the level): their noise is nearly independent
  // (docs/measurement.md, "The step contrast").
  double contrast = estimate_->plateau_mean - estimate_->background_mean;
  contrast_interior_ = contrast;
  // Objects that clip: the interior says nothing of the contrast, the rims
  // below the clip do (clipped_rims.hpp).
  if (estimate_->plateau_saturated && settings_.blur_sigma_um && blur_variance) {
    out.clip = clipped_level(intake, *blur_variance);
    if (out.clip) {
      iso_ = out.clip->level();
      const auto& sg = settings_.gaussian_sigma_um;
      if (sg[0] > 0 && sg[1] > 0 && sg[2] > 0) out.roughness = roughness(out.clip->slope_contrast(), *blur_variance);
      return out;
    }
  }
  std::vector<threshold::ComponentSteps> components;
  if (blur_variance) step_contrast_ = rim_contrast(contrast, &components, intake, live, prefilter, *blur_variance);
  if (step_contrast_) {
    contrast = 0.5 * (contrast + *step_contrast_);
    if (settings_.vertices == VertexMode::Exact) {
      out.object_levels = ObjectLevels::from_components(std::move(components), stride, slices);
    }
  }
  iso_ = estimate_->background_mean + 0.5 * contrast;
  const auto& sg = settings_.gaussian_sigma_um;
  if (blur_variance && sg[0] > 0 && sg[1] > 0 && sg[2] > 0 && contrast > 0) {
    out.roughness = roughness(contrast, *blur_variance);
  }
  return out;
}

// The noise at the iso: shot noise, its variance half-way between the
// background's and the plateau's. Its z voxel: the mean step of the sample
// slices (the only ones sure to be present).
Roughness LevelResolution::roughness(double contrast, const std::array<double, 3>& blur_variance) const {
  const int n = samples_total(), last = (n - 1) * settings_.auto_iso_stride;
  const double dz = (slices_[last].z_um - slices_[0].z_um) / last;
  const Grid& grid = slices_.grid;
  const auto& sg = settings_.gaussian_sigma_um;
  return Roughness::of_smoothed_noise(0.5 * (estimate_->background_variance + estimate_->plateau_variance),
                                      {grid.pixel_x_um, grid.pixel_y_um, dz}, {sg[0], sg[1], sg[2]},
                                      blur_variance, contrast);
}

// The contrast from the sample slices' steps across the level
// (threshold/step_contrast.hpp), smoothed as the measurement smooths them
// (for stride 1 the very values it measures). One pass in z order: each
// sample slice restored and smoothed, the accumulator keeping four smoothed
// slices and its level bins (a window of +-C/8 around the interior's level,
// beyond which the rim's contrast is not used). nullopt without the blur,
// without smoothing, or when the level leaves the window.
// components: with per-object levels, the step sums of each 2-D component at
// the interior's level (StepSettings::attribute_level).
std::optional<double> LevelResolution::rim_contrast(double c0, std::vector<threshold::ComponentSteps>* components,
                                                    SliceIntake& intake, LiveSmoothing& live, Prefilter3D& prefilter,
                                                    const std::array<double, 3>& blur_variance) const {
  const auto& sg = settings_.gaussian_sigma_um;
  if (!settings_.blur_sigma_um || !(sg[0] > 0 && sg[1] > 0 && sg[2] > 0) || !(c0 > 0)) {
    return std::nullopt;
  }
  const int n = samples_total(), stride = settings_.auto_iso_stride;
  const Grid& grid = slices_.grid;
  if (n < 4 || grid.width < 5 || grid.height < 5) return std::nullopt;
  // The pass's own smoother over the sample slices; live, they were
  // smoothed already, by the measurer's (whose kernels are the same).
  std::optional<filters::SliceSmoother> own;
  if (!live.on()) own.emplace(grid.width, grid.height, n, grid.pixel_x_um, grid.pixel_y_um, sg);
  const filters::SliceSmoother& sm = own ? *own : *prefilter.gaussian();
  const int last = (n - 1) * stride;
  const double dz = (slices_[last].z_um - slices_[0].z_um) / (n - 1);
  threshold::StepSettings ss;
  ss.width = grid.width;
  ss.height = grid.height;
  ss.pixel_x_um = grid.pixel_x_um;
  ss.pixel_y_um = grid.pixel_y_um;
  ss.blur_variance_um2 = blur_variance;  // PSF + the smoother's lateral part
  // The raw noise at the level: half-way between background and plateau.
  const double variance = 0.5 * (estimate_->background_variance + estimate_->plateau_variance);
  const std::vector<double> kx = sm.kernel_x(), ky = sm.kernel_y(), kz = threshold::uniform_z_weights(sg[2], dz);
  // The profile is taken as Gaussian (fourth cumulants left at 0): the
  // smoother's discrete kernels are not, but with the data's own sampling
  // (a point-sampled PSF or a partial-volume box) the first-order
  // (Edgeworth) term is right in one case and wrong in the other
  // (docs/measurement.md, "The step contrast", profile shape).
  ss.noise = threshold::step_noise(variance, {kx, ky, kz}, {grid.pixel_x_um, grid.pixel_y_um, dz});
  ss.provisional_contrast = c0;
  const double b = estimate_->background_mean, level = b + 0.5 * c0;
  ss.level_lo = level - c0 / 8;
  ss.level_hi = level + c0 / 8;
  if (components) ss.attribute_level = level;
  threshold::StepAccumulator acc(ss);
  if (live.on()) {
    live.step_pass(acc);
  } else {
    step_pass_over_samples(*own, acc, intake, prefilter);
  }
  const auto c = acc.contrast(b, c0);
  if (!c || !std::isfinite(*c) || !(*c > 0)) return std::nullopt;
  if (components) *components = acc.components();
  return c;
}

// The step pass's slices: each sample slice restored and smoothed, in z
// order, into acc. The sample slices, held here or read back from the
// store, are read in place until the smoother releases them (a store's copy
// is then let go).
void LevelResolution::step_pass_over_samples(filters::SliceSmoother& sm, threshold::StepAccumulator& acc,
                                             SliceIntake& intake, const Prefilter3D& prefilter) const {
  const int n = samples_total(), stride = settings_.auto_iso_stride;
  const Grid& grid = slices_.grid;
  const int bits = slices_.bits;
  std::vector<std::shared_ptr<const void>> owners(static_cast<std::size_t>(n));
  std::vector<filters::SliceSmoother::Deltas> deltas(static_cast<std::size_t>(n));
  auto deltas_of = [&](int i) { return &deltas[std::size_t(i)]; };
  for (int j = 0; j < n; ++j) {
    const SliceRecord& r = slices_[j * stride];
    const ReadSlice samples = intake.held_samples(j * stride);
    owners[std::size_t(j)] = samples.owner;
    deltas[std::size_t(j)] = prefilter.clip_deltas(bits, samples.view.data, grid.width, grid.height);
    for (int f : sm.add(j, r.z_um, filters::SliceInput::view(bits, samples.view.data))) {
      std::vector<float> smoothed = sm.take(f);  // finishes it: its z variance is known after
      prefilter.add_clip_deltas(sm, f, deltas_of, smoothed);
      std::vector<float> spare = acc.add(slices_[f * stride].z_um, sm.variance_z_um2(f), std::move(smoothed));
      sm.recycle(spare);
    }
    for (int i : sm.take_released()) {
      owners[std::size_t(i)].reset();
      filters::SliceSmoother::Deltas().swap(deltas[std::size_t(i)]);
    }
  }
}

// The sample slices, all at once (a clipped channel only), and the PSF's
// and the prefilter's variances apart: the clip acts between the two.
std::optional<ClipOffset> LevelResolution::clipped_level(SliceIntake& intake,
                                                         const std::array<double, 3>& blur_variance) {
  const int n = samples_total(), stride = settings_.auto_iso_stride;
  std::vector<ReadSlice> held;
  std::vector<SliceView> views;
  std::vector<double> z;
  for (int j = 0; j < n; ++j) {
    held.push_back(intake.held_samples(j * stride));
    views.push_back(held.back().view);
    z.push_back(slices_[j * stride].z_um);
  }
  const auto& s = *settings_.blur_sigma_um;
  const std::array<double, 3> psf{s[0] * s[0], s[1] * s[1],
                                  s[2] * s[2] * settings_.axial_scale * settings_.axial_scale};
  const auto& sg = settings_.gaussian_sigma_um;
  const std::array<double, 3> prefilter{blur_variance[0] - psf[0], blur_variance[1] - psf[1], sg[2] * sg[2]};
  ClippedRims rims = read_clipped_rims(slices_.grid, views, z, *estimate_, psf, prefilter);
  clip_note_ = rims.note;
  if (rims.offset) contrast_interior_ = rims.contrast;
  return std::move(rims.offset);
}

void LevelResolution::report(MeasurementResult& res, int received, double data_min, double data_max) const {
  res.iso_resolved = iso_.has_value();
  res.contrast_interior = contrast_interior_;
  res.contrast_steps = step_contrast_.value_or(0.0);
  res.iso = iso_.value_or(0.0);
  if (!iso_) {
    const int stride = settings_.auto_iso_stride;
    res.warnings.push_back("auto iso is resolved once its sample slices are all present (" +
                           std::to_string(samples_received_) + "/" + std::to_string(samples_total()) +
                           (stride > 1 ? ", every " + std::to_string(stride) + " slices)" : " slices)"));
    return;
  }
  if (estimate_ && !estimate_->valid) {
    res.warnings.push_back("auto iso failed: " + estimate_->note);
  } else if (!clip_note_.empty()) {
    res.warnings.push_back("auto iso: " + clip_note_);
  } else if (estimate_ && !estimate_->note.empty()) {
    res.warnings.push_back("auto iso: " + estimate_->note);
  }
  if (received > 0 && *iso_ > data_max) {
    std::ostringstream os;
    os << "iso " << *iso_ << " is above the data maximum " << data_max << ": no voxel is in, nothing to measure";
    res.warnings.push_back(os.str());
  } else if (received > 0 && *iso_ <= data_min) {
    std::ostringstream os;
    os << "iso " << *iso_ << " is at or below the data minimum " << data_min
       << ": every voxel is in, the stack is one object cut by the border";
    res.warnings.push_back(os.str());
  }
}

}  // namespace pinhole::processing::mc
