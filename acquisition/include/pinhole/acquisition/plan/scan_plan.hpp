#pragma once
// A scan plan: which z positions, in which passes, with which channels, measured how.
// Parsed from config/scans/*.yaml; every value is validated where it is read.

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "pinhole/acquisition/plan/config_place.hpp"
#include "pinhole/acquisition/plan/mixing_matrix_file.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/dye.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/local_operator.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::acquisition {

// The merged z grid every pass contributes to, in stage coordinates (µm).
struct ZGrid {
  double start_um = 0.0;
  double step_um = 0.1;
  int slices = 1;
  // `relative_to: focus`: start_um is an offset from wherever the stage stands
  // when the scan starts (the microscopist focused there), not a stage position.
  bool relative_to_focus = false;
  double z_um(int grid_index) const { return start_um + step_um * grid_index; }
  double stop_um() const { return z_um(slices - 1); }
  // The grid in stage positions: a relative grid moved to `focus_um`, an absolute one as it is.
  ZGrid anchored_at(double focus_um) const;
};

enum class PassDirection { Up, Alternating };

// `count` interleaved passes: pass p visits grid indices p, p + count, p + 2·count, ...
// so a dual-pass scan is two passes offset by half the pass step.
struct PassPlan {
  int count = 1;
  PassDirection direction = PassDirection::Up;
  // Grid indices of pass `pass` in the order the stage visits them.
  std::vector<int> grid_indices(int pass, int slices) const;
};

struct SettlePlan {
  double time_ms = 0.0;        // always waited after the move completes
  double tolerance_um = 0.0;   // > 0: also wait until |read-back - target| < tolerance
  double timeout_ms = 1000.0;  // for the tolerance wait
};

// Approach every z from below: a move downwards first goes overshoot_um further
// down, then up to the target, so gear and screw backlash is always taken up
// the same way and the read-back lands within tolerance.
struct BacklashPlan {
  bool enabled = false;
  double overshoot_um = 0.0;
};

// N frames at each z combined into one plane: their mean (rounded) or their sum
// (clipped at the format's maximum).
struct AveragingPlan {
  int frames = 1;
  bool sum = false;
};

enum class ChannelOrder { FrameSequential, StackSequential };

struct ChannelPlan {
  std::string name;
  drivers::Dye dye;
  drivers::LightPathSettings light;
  drivers::DetectorSettings detector;
  AveragingPlan averaging;
  bool measure = false;
  processing::MeasureSettings measure_settings;
  // `measure: {local_operator: NAME[:SIZE]}`: applied to every frame before
  // the measurers take it (the stack keeps the raw frames).
  std::optional<processing::LocalOperator> local_operator;
  // `blur_correction: psf`: the instrument's PSF for this channel fills
  // measure_settings.blur_sigma_um when the scan starts.
  bool blur_from_instrument_psf = false;
  // `method: dividing-cubes`: measured with dividing cubes (single pass, a
  // numeric iso) instead of marching cubes; measure_settings then holds the
  // level, min_object_um3 and axial_scale it shares.
  std::optional<processing::DividingCubesSettings> dividing_cubes{};
  // Where the plan wrote what the instrument check reads (instrument_check.hpp);
  // a laser line or band the plan leaves to the dye is placed at `dye`.
  ConfigPlace dye_at, laser_line_at, emission_at, gain_at;
  std::optional<ConfigPlace> exposure_at;  // set when the plan gives exposure_us (a camera's)
  bool laser_line_from_dye = false;
  bool emission_from_dye = false;
};

// `chondron: {cell: CHANNEL, capsule: CHANNEL}`: the plan images chondrons, the
// chondrocyte in one measured channel and its pericellular capsule in another;
// the report derives cell, total and pericellular volume of each chondron.
//
// `unmixing: {matrix: FILE}`: the two channels are unmixed with the
// bleed-through matrix FILE before they are measured; `bleach_normalisation:
// true`: each is rescaled to its first frame (the rate from the interleaved
// passes, so passes >= 2). Both need every plane of the two channels, so the
// measurement of these channels starts when the scan's last frame is in.
struct ChondronChannels {
  std::string cell;
  std::string capsule;
  std::optional<MixingMatrixFile> unmixing;
  bool bleach_normalisation = false;
  bool corrected() const { return unmixing || bleach_normalisation; }
};

// `time: {interval_s: 30, points: 40}` (or `duration_s` instead of `points`):
// the plan's whole stack, every pass and channel, repeated at fixed intervals
// measured from each stack's start (docs/time-lapse.md).
struct TimeLapsePlan {
  double interval_s = 0.0;
  int points = 1;
  double duration_s() const { return interval_s * (points - 1); }
  ConfigPlace interval_at;
};

struct ScanPlan {
  std::string name;
  std::string description;
  std::filesystem::path source;  // the plan file
  std::filesystem::path hardware_profile;
  std::filesystem::path dye_library;
  // `simulation: {specimen: ...}`: what a simulated instrument looks at for this
  // plan, in place of its profile's specimen. Refused on real hardware.
  std::optional<std::filesystem::path> simulated_specimen;
  ZGrid grid;
  PassPlan passes;
  SettlePlan settle;
  BacklashPlan backlash;
  std::vector<ChannelPlan> channels;
  ChannelOrder order = ChannelOrder::FrameSequential;
  std::optional<ChondronChannels> chondron;
  std::optional<TimeLapsePlan> time;
  int frame_timeout_ms = 10000;  // a point scanner's 512 x 512 frame at 8 us dwell takes 2 s
  // Where the grid's first z key, the detector's ROI, `chondron` and
  // `simulation` were written, for the instrument check.
  ConfigPlace grid_at, roi_at, chondron_at, simulation_at;
};
std::ostream& operator<<(std::ostream& os, const ScanPlan& plan);

// Loads and validates a plan file; throws drivers::ConfigError (file:line:col: key message).
ScanPlan load_plan(const std::filesystem::path& path);
// The same from an already parsed document (the dye library path is resolved from it).
ScanPlan parse_plan(const drivers::ConfigNode& root);

}  // namespace pinhole::acquisition
