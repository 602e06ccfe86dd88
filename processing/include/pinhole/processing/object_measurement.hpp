#pragma once

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace pinhole::processing {

// One connected object. Everything in micrometres.
struct ObjectMeasurement {
  int id = 0;  // 1-based, ordered by (min z, min y, min x) of the object's first voxel
  double volume_um3 = 0;           // material: outer shell minus cavities
  double enclosed_volume_um3 = 0;  // cavities filled: what the outer shell encloses
  double area_um2 = 0;             // area of the outer shell
  std::array<double, 3> centroid_um{};  // of the enclosed solid, x, y, z
  std::array<double, 3> bbox_min_um{}, bbox_max_um{};  // of the surface
  std::uint64_t voxels = 0;   // voxels with value >= iso
  double sphericity = 0;      // pi^(1/3) (6 V_enclosed)^(2/3) / A; 1 for a ball
  bool touches_border = false;  // reaches the background padding around the stack
  bool closed = false;  // false while a slab next to one of its slices is still unmeasured
  // Blur-bias corrections already included in volume_um3 and area_um2 (0
  // unless MeasureSettings::blur_sigma_um is set).
  double volume_correction_um3 = 0, area_correction_um2 = 0;
  // With the blur correction on: its iso-surface is thinner on average
  // (3 V / A) than twice the blur's widest sigma (docs/measurement.md,
  // "Limits of the correction"): noise or a speck the blur does not resolve,
  // listed uncorrected (the corrections above are 0, iso is the channel's).
  bool below_resolution = false;
  // The level its numbers are for: MeasurementResult::iso, or with an auto
  // iso whose rim step contrast is read per object, the object's own
  // (docs/measurement.md, "Per-object level"; the move to it is in the
  // corrections above).
  double iso = 0;
};

struct MeasurementResult {
  std::vector<ObjectMeasurement> objects;  // only objects with volume >= min_object_um3
  int small_objects = 0;                   // counted, not listed
  double iso = 0;                          // the level actually used
  bool iso_resolved = false;               // false while an auto iso still waits for data
  // An auto iso with gaussian-3d: the contrasts (plateau - background) the
  // level is built from, the interior's and the rim's steps'
  // (docs/measurement.md, "The step contrast"); 0 when not used.
  double contrast_interior = 0, contrast_steps = 0;
  int slices_received = 0, slabs_measured = 0, slabs_total = 0;
  bool final = false;
  double data_min = 0, data_max = 0;  // over the slices received so far
  std::vector<std::string> warnings;  // e.g. an iso outside the data range
};

std::ostream& operator<<(std::ostream& os, const ObjectMeasurement& object);
std::ostream& operator<<(std::ostream& os, const MeasurementResult& result);

}  // namespace pinhole::processing
