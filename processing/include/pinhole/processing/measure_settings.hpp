#pragma once

#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "pinhole/processing/prefilter.hpp"

namespace pinhole::processing {

// Where a surface vertex sits on a cube edge whose ends straddle the iso-level.
enum class VertexMode {
  Exact,     // linear interpolation of the iso-level along the edge (default)
  Midpoint,  // the edge midpoint (the 1998 report's other option)
};

// How a cube face with two diagonal in-corners and two diagonal out-corners is
// resolved. A face's decision depends only on its own four values, so the two
// cubes sharing it always agree and the surface is crack-free in every mode.
enum class AmbiguityMode {
  Asymptotic,     // Nielson-Hamann asymptotic decider (default)
  LargerVolume,   // always join the in-corners (the report's larger-volume configuration)
  SmallerVolume,  // always separate them (the report's smaller-volume configuration)
};

struct MeasureSettings {
  std::optional<double> iso;  // empty = auto (see estimate_iso.hpp)
  VertexMode vertices = VertexMode::Exact;
  AmbiguityMode ambiguity = AmbiguityMode::Asymptotic;
  // Applied to every slice before anything else. gaussian-3d by default: on
  // photon-limited data it is what keeps area and volume within 1 % at once
  // (docs/measurement.md), and its own blur is corrected.
  Prefilter prefilter = Prefilter::Gaussian3D;
  // Standard deviations (x, y, z, in um; z after axial_scale) of the
  // gaussian-3d prefilter.
  std::array<double, 3> gaussian_sigma_um{0.25, 0.25, 0.25};
  double min_object_um3 = 0.0;  // smaller objects are counted, not listed
  double axial_scale = 1.0;     // multiplies z distances (refractive-index mismatch)
  // Standard deviations (x, y, z, in um, z before axial_scale) of the Gaussian
  // blur the data has been through: the PSF plus any smoothing. When set, the
  // blur's curvature bias is corrected: the half-maximum surface of a blurred
  // object sits about sigma_n^2 * H inside the true one (sigma_n^2 = variance
  // along the normal, H = mean curvature), see docs/measurement.md. The
  // gaussian-3d prefilter's own blur is added by the measurer (and corrected
  // even when this is not set).
  std::optional<std::array<double, 3>> blur_sigma_um;
  // Keep the triangles for StreamingMeasurer::mesh(). Off by default: the
  // numbers never need them, and they cost memory in proportion to the surface.
  bool keep_mesh = false;
  // iso auto is estimated from the slices whose grid index is a multiple of
  // this, and resolved as soon as those are all present. 1 = the whole stack
  // (every slice waits until the last one: in memory, or in the measurer's
  // SliceStore). A multi-pass scan gives its
  // pass count: the level comes from pass 1, so pass 2's slabs are measured
  // as they arrive and the result is final right after the last slice.
  int auto_iso_stride = 1;
  // Threads that prepare slices and polygonise slabs (1..64), the one calling
  // push() included. With more than one, slabs are measured in parallel and
  // push() returns before its slabs are done (complete() and the results wait
  // for them); the numbers and the mesh are the same bits for every count.
  int threads = 1;
};

std::string_view to_string(VertexMode mode);
std::string_view to_string(AmbiguityMode mode);
std::optional<VertexMode> parse_vertex_mode(std::string_view text);        // "exact", "midpoint"
std::optional<AmbiguityMode> parse_ambiguity_mode(std::string_view text);  // "asymptotic",
                                                                           // "larger-volume",
                                                                           // "smaller-volume"
std::string to_string(const MeasureSettings& settings);

std::ostream& operator<<(std::ostream& os, VertexMode mode);
std::ostream& operator<<(std::ostream& os, AmbiguityMode mode);
std::ostream& operator<<(std::ostream& os, const MeasureSettings& settings);

}  // namespace pinhole::processing
