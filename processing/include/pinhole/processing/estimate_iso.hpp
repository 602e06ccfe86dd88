#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

// A half-maximum iso-level estimated from the data.
struct IsoEstimate {
  double background = 0;  // median of voxels far from any bright voxel
  double plateau = 0;     // median of voxels deep inside the bright phase
  double iso = 0;         // (background + plateau) / 2
  double split = 0;       // Otsu level separating the two phases
  bool valid = false;     // false when the data has no two phases (e.g. constant)
  bool plateau_saturated = false;  // the plateau median sits at the top of the range
  // For linear smoothing (gaussian-3d), which averages values instead of
  // ranking them: the mean of the background voxels (a median of a
  // low-photon Poisson background sits below its mean), and what a plateau
  // voxel clipped at the top of the range holds on average, E[X | X >= top -
  // 0.5] under a model of the plateau: X^p Gaussian, p = 0.611 the power that
  // makes photon counts through a PMT (excess noise 1.2) symmetric, centre =
  // its median, spread = median minus its 15.87 % quantile (both untouched by
  // the clipping, interpolated within their bins); = top when nothing is
  // clipped.
  double background_mean = 0;
  double clipped_mean = 0;
  double plateau_mean = 0;  // mean of the plateau voxels, clipped ones as clipped_mean
  // Variances of the background voxels and of the plateau voxels (clipped
  // ones by the model's E[X^2 | clipped]): the noise the smoothing leaves.
  double background_variance = 0, plateau_variance = 0;
  double clipped_second_moment = 0;  // E[X^2 | clipped] under the model
  std::string note;                // why it is not valid, or what to beware of
  // What a clipped voxel holds on average given the local mean E[X] (a rim
  // voxel's clipped value is lower than a deep one's): a ladder of (E[X],
  // E[X | clipped]) from the plateau's model with the spread following shot
  // noise; empty when nothing is clipped.
  std::vector<float> clip_table_local, clip_table_value;
  float clipped_mean_near(double local_mean) const;
};

// For linear smoothing: the samples of one slice (8 or 16 bit, tightly
// packed) as floats, each voxel at the top of the range replaced by
// clipped_mean_near(the mean of its eight in-plane neighbours, their clipped
// ones taken as clipped_mean). Per slice, so the same for any arrival order.
void restore_clipped(const IsoEstimate& e, int bits, const void* samples, int width, int height,
                     float* out);
// The same, sparse: the clipped voxels only, as (pixel y * width + x, the
// value restore_clipped() gives it), pixels increasing. What a linear filter
// that reads the samples in place adds to them (filters/slice_input.hpp).
std::vector<std::pair<std::uint32_t, float>> restored_clipped(const IsoEstimate& e, int bits, const void* samples,
                                                              int width, int height);

// What restored_clipped() reads of a slice, taken before the estimate is
// known: its clipped voxels, each with the samples of its in-plane
// neighbours (clipped to the slice) in raster order.
struct ClippedVoxels {
  int bits = 8;
  std::vector<std::uint32_t> at;            // pixel y * width + x, increasing
  std::vector<std::uint32_t> first;         // neighbours of voxel i: [first[i], first[i + 1])
  std::vector<std::uint16_t> neighbours;
  std::size_t size() const { return at.size(); }
};
ClippedVoxels clipped_voxels(int bits, const void* samples, int width, int height);
// restored_clipped() of the slice they were taken from: the same bits.
std::vector<std::pair<std::uint32_t, float>> restored_clipped(const IsoEstimate& e, const ClippedVoxels& clipped);

// Robust half-maximum level of a stack (slices in z order, all the same size
// and bit depth; throws std::invalid_argument otherwise):
//   1. split: Otsu's threshold of the histogram of all voxels;
//   2. plateau: median of the voxels whose neighbourhood (3 x 3 in plane,
//      reach_z slices up and down, clipped to the stack) is above the split
//      but for the voxel itself, which may hold any value: the blurred rim is
//      excluded, the voxel's own noise is not truncated at the split, and a
//      median (unlike a mean) is not pulled down when noisy interiors clip at
//      the top of the range. When that leaves under 1 in 32 of the voxels
//      at or above the split (at a few photons hardly any neighbourhood is
//      wholly above it), the neighbourhood is asked to lie above split
//      (1 - k/8) instead, for the first k = 1..4 that keeps enough, else
//      k = 4, a class whose mean is below the split never (the note says so);
//   3. background: median of the voxels whose whole neighbourhood (the same
//      box) is below the split - far from every object, so blur does not lift it;
//   4. iso = (background + plateau) / 2.
// reach_z: 1 for the 3x3x3 box; the measurer passes ceil(1.5 sigma_z / z
// step) of the PSF when it knows it (an axial blur wider than a slice leaves a
// shoulder one slice inside the split).
// Also fills background_mean, clipped_mean, plateau_mean and the clip table
// (see above). Falls back to the medians of the two Otsu classes when no
// voxel qualifies.
IsoEstimate estimate_iso(std::span<const SliceView> slices, int reach_z = 1);

// One slice as estimate_iso's reader hands it over: the view, and whatever
// keeps its pixels alive (empty when they outlive the estimate).
struct ReadSlice {
  SliceView view;
  std::shared_ptr<const void> owner;
};
// The same estimate (the same bits) from `depth` slices read one at a time,
// in z order, through read(z): every slice is read twice (its histogram, then
// its neighbourhoods; up to four more times when the plateau is noisy and its
// class is counted at lower levels), and at most reach_z + 1 of them are kept
// at once, so a stack held outside memory (slice_store.hpp) is estimated in a
// few slices.
// counted: the histogram of every sample of those slices, when the caller
// counted them as they came (count_samples(), in any order: the same counts);
// each slice is then read once.
IsoEstimate estimate_iso(int depth, const std::function<ReadSlice(int)>& read, int reach_z = 1,
                         const std::vector<std::uint64_t>* counted = nullptr);
// The plateau and background classes of estimate_iso (steps 2 and 3), for
// any split, counted as 8-bit slices come in z order: per voxel, the smallest
// sample of its neighbourhood without itself (a plateau voxel's is >= the
// split) and the largest with itself (a background voxel's is below it),
// each in a 256 x 256 histogram against the voxel's own value. A voxel is
// counted once the slices reach_z above it are in (all of them, at the end
// of the stack). Memory: the histograms (2 MB), 4 slices, and the 2 reach_z + 1
// slices of the z window, copied unless they come with an owner.
class NeighbourhoodCounts {
 public:
  NeighbourhoodCounts(int width, int height, int depth, int reach_z);
  // The next slice in z order: width * height samples, tightly packed.
  // With an owner they are read in place, kept alive by it for as long as
  // the window holds them (2 reach_z + 1 slices); without one, copied.
  // Throws std::logic_error beyond the depth.
  void add(const std::uint8_t* samples, std::shared_ptr<const void> owner = nullptr);
  int added() const { return added_; }
  bool complete() const { return counted_ == depth_; }
  int reach_z() const { return reach_; }
  std::uint64_t voxels() const { return std::uint64_t(width_) * height_ * depth_; }
  // With every slice added: the plateau's histogram (by value) and count,
  // and those of the voxels whose neighbourhood holds a sample >= split.
  void classes(std::size_t split, std::vector<std::uint64_t>& plateau, std::uint64_t& plateau_n,
               std::vector<std::uint64_t>& near, std::uint64_t& near_n) const;

 private:
  void count(int z);  // slice z's voxels, its neighbourhood's slices all in
  int width_, height_, depth_, reach_;
  int added_ = 0, counted_ = 0;
  struct Plane {
    const std::uint8_t* samples = nullptr;
    std::shared_ptr<const void> owner;  // keeps samples alive, or empty: they are copy's
    std::vector<std::uint8_t> copy;
  };
  std::vector<Plane> planes_;  // slice z at z % (2 reach + 1)
  std::vector<std::uint8_t> z_max_, z_min_, box_max_, box_min_, row_, self_rows_;  // count()'s
  static constexpr std::size_t kBins = 256 * 256;
  std::vector<std::uint64_t> by_min_, by_max_;  // [even/odd pixels][neighbourhood min or max][value]
};
// estimate_iso() of the slices counted: the same bits. counted: the histogram
// of all their samples (count_samples()). Throws std::logic_error before the
// last slice.
IsoEstimate estimate_iso(const std::vector<std::uint64_t>& counted, const NeighbourhoodCounts& counts);

// Adds the samples of one slice to a histogram of 256 (8-bit) or 65536
// (16-bit) levels, sized on first use; throws std::invalid_argument when the
// bit depth changes.
void count_samples(const SliceView& slice, std::vector<std::uint64_t>& histogram);

std::ostream& operator<<(std::ostream& os, const IsoEstimate& estimate);

}  // namespace pinhole::processing
