#pragma once

// One slice of the grid as the measurer holds it, from its push until both of
// its slabs are measured, and the table of them all (SliceTable).

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "filters/slice_smoother.hpp"
#include "measure/mesh_edges.hpp"
#include "measure/slice_preparation.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/grid.hpp"
#include "runtime/spare_buffers.hpp"
#include "threshold/step_contrast.hpp"

namespace pinhole::processing::mc {

// Where a slice is on its way through the measurer. The transitions:
//   Absent -> Held        pushed, its pixels kept here
//   Absent -> Stored      pushed, and waiting in the SliceStore at once
//   Held   -> Stored      (the same, when the pixels were copied first)
//   Stored -> Held        read back from the store
//   Held   -> Fed         handed to the 3-D prefilter, its window incomplete
//   Held | Fed | Stored -> Usable   final: handed to stage B (Stored: live
//                                   smoothing, whose smoothed copy is used)
//   Usable -> Released    both of its slabs measured, its pixels let go
enum class SliceState : std::uint8_t { Absent, Held, Stored, Fed, Usable, Released };

struct SliceRecord {
  SliceState state = SliceState::Absent;
  double z_um = 0;  // scaled by axial_scale
  runtime::SliceBuffer<std::uint8_t> raw8;
  runtime::SliceBuffer<std::uint16_t> raw16;
  // Or, pushed with an owner (StreamingMeasurer::push's keep_alive): the
  // caller's pixels, tightly packed, kept alive instead of copied.
  std::shared_ptr<const void> owner;
  const void* shared_pixels = nullptr;
  bool range_pending = false;  // its classification finds the range
  std::unique_ptr<PreparedSlice> prepared;
  // Mesh edges lying in this slice, from the slab below / above it, waiting
  // for the other slab (only with the blur correction).
  std::vector<HalfEdge> edges_from_lower_slab, edges_from_upper_slab;
  // gaussian-3d: the smoothed slice (until prepared) and the z variance the
  // smoothing added here.
  std::vector<float> smoothed;
  double smoothing_variance_z = 0;
  // gaussian-3d with auto iso: the clip restoration of its samples, as the
  // smoother adds it (SliceSmoother::Deltas), until the smoother lets it go;
  // and, with live smoothing, its clipped voxels until the level is known.
  filters::SliceSmoother::Deltas clip_deltas;
  ClippedVoxels clipped;
  // Per-object levels: the rim's step sums of the components the auto iso's
  // step pass found in this slice, by their brightest pixel (y * width + x),
  // until the slice is labelled; then by the label that pixel has.
  std::vector<threshold::ComponentSteps> step_anchors;
  std::vector<std::pair<std::int32_t, threshold::StepSums>> step_labels;

  bool present() const { return state != SliceState::Absent; }
  bool stored() const { return state == SliceState::Stored; }
  bool usable() const { return state == SliceState::Usable || state == SliceState::Released; }
  void become(SliceState next) {
    assert(allowed(state, next));
    state = next;
  }
  static constexpr bool allowed(SliceState from, SliceState to) {
    using S = SliceState;
    switch (to) {
      case S::Held: return from == S::Absent || from == S::Stored;
      case S::Stored: return from == S::Absent || from == S::Held;
      case S::Fed: return from == S::Held;
      case S::Usable: return from == S::Held || from == S::Fed || from == S::Stored;
      case S::Released: return from == S::Usable;
      case S::Absent: return false;
    }
    return false;
  }

  const std::uint8_t* pixels8() const {
    return shared_pixels ? static_cast<const std::uint8_t*>(shared_pixels) : raw8.data();
  }
  const std::uint16_t* pixels16() const {
    return shared_pixels ? static_cast<const std::uint16_t*>(shared_pixels) : raw16.data();
  }
  const void* pixels(int bits) const {
    return bits == 8 ? static_cast<const void*>(pixels8()) : pixels16();
  }
};

// Every slice of the grid, with what is fixed by the first push.
struct SliceTable {
  Grid grid;
  int bits = 0;  // 8 or 16, fixed by the first slice (workers read it)
  std::vector<SliceRecord> slices;
  int received = 0;

  explicit SliceTable(Grid g) : grid(g), slices(std::size_t(g.depth)) {}
  SliceRecord& operator[](int k) { return slices[std::size_t(k)]; }
  const SliceRecord& operator[](int k) const { return slices[std::size_t(k)]; }
  int depth() const { return grid.depth; }
  bool complete() const { return received == grid.depth; }
  // z of slice k; the virtual slices beyond both ends one neighbouring step away.
  double z_of(int k) const {
    if (k < 0) return 2 * slices[0].z_um - slices[1].z_um;
    if (k >= grid.depth) return 2 * slices[std::size_t(grid.depth - 1)].z_um - slices[std::size_t(grid.depth - 2)].z_um;
    return slices[std::size_t(k)].z_um;
  }
  bool neighbour_present(int k) const {
    return (k > 0 && slices[std::size_t(k - 1)].present()) ||
           (k + 1 < grid.depth && slices[std::size_t(k + 1)].present());
  }
  // The z variance a 3-D prefilter added at slice k (the virtual slices take their neighbour's).
  double smoothing_variance_z(int k) const {
    return slices[std::size_t(std::clamp(k, 0, grid.depth - 1))].smoothing_variance_z;
  }
  std::size_t pixels() const { return std::size_t(grid.width) * std::size_t(grid.height); }
  // Slice k's samples as the polygoniser reads them: the pixels as kept, or
  // the 3-D prefilter's output (smoothed); beyond the stack, a virtual slice
  // of padding `pad`.
  SliceSamples samples_of(int k, bool smoothed, double pad) const {
    SliceSamples out;
    out.width = grid.width;
    out.height = grid.height;
    out.pad = pad;
    if (k < 0 || k >= grid.depth) return out;
    const SliceRecord& rec = slices[std::size_t(k)];
    if (smoothed) {
      out.data = rec.smoothed.data();
      out.type = SliceSamples::Type::F32;
    } else if (bits == 8) {
      out.data = rec.pixels8();
      out.type = SliceSamples::Type::U8;
    } else {
      out.data = rec.pixels16();
      out.type = SliceSamples::Type::U16;
    }
    return out;
  }
};

}  // namespace pinhole::processing::mc
