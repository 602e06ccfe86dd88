#include "measure/live_smoothing.hpp"

#include <limits>

namespace pinhole::processing::mc {

LiveSmoothing::LiveSmoothing(SliceTable& slices, SliceIntake& intake, Prefilter3D& prefilter, bool wanted)
    : slices_(slices), intake_(intake), prefilter_(prefilter) {
  if (!wanted || !intake.store()) return;
  smoothed_store_ = intake.store()->another();
  row_range_store_ = intake.store()->another();
  on_ = smoothed_store_ && row_range_store_;
}

bool LiveSmoothing::smooth(int k) {
  SliceRecord& rec = slices_[k];
  const Grid& g = slices_.grid;
  const int bits = slices_.bits;
  ClippedVoxels clipped = clipped_voxels(bits, rec.pixels(bits), g.width, g.height);
  if (clipped_ + clipped.size() > kClippedBudget) return false;
  clipped_ += clipped.size();
  rec.clipped = std::move(clipped);
  ++next_;
  filters::StackFilter& smoother = prefilter_.filter();
  for (int j : smoother.add(k, rec.z_um, filters::SliceInput::view(bits, rec.pixels(bits)))) {
    std::vector<float> out = smoother.take(j);
    slices_[j].smoothing_variance_z = smoother.variance_z_um2(j);
    smoothed_store_->keep(j, SliceView{g.width * int(sizeof(float)), g.height, 8, out.data(), 0});
    keep_row_ranges(j, out);
    smoother.recycle(out);
  }
  drop_released();
  return true;
}

// (The last slice is not in the store: the level still reads it.)
void LiveSmoothing::drop_released() {
  for (int j : prefilter_.filter().take_released()) {
    if (slices_[j].stored()) intake_.drop_pixels(slices_[j]);
  }
}

void LiveSmoothing::keep_row_ranges(int j, const std::vector<float>& smoothed) {
  const std::size_t w = std::size_t(slices_.grid.width), h = std::size_t(slices_.grid.height);
  row_ranges_.resize(2 * h);
  for (std::size_t y = 0; y < h; ++y) {
    const float* row = smoothed.data() + y * w;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (std::size_t x = 0; x < w; ++x) {  // (a NaN compares false: ignored)
      lo = row[x] < lo ? row[x] : lo;
      hi = row[x] > hi ? row[x] : hi;
    }
    row_ranges_[y] = lo;
    row_ranges_[h + y] = hi;
  }
  row_range_store_->keep(j, SliceView{int(2 * h * sizeof(float)), 1, 8, row_ranges_.data(), 0});
}

void LiveSmoothing::count(int k, int reach_z) {
  if (k == 0) return;  // (the reach needs the z step)
  const Grid& g = slices_.grid;
  if (k == 1) {
    counts_.emplace(g.width, g.height, g.depth, reach_z);
    const ReadSlice first = intake_.held_samples(0);
    counts_->add(static_cast<const std::uint8_t*>(first.view.data), first.owner);
  }
  counts_->add(slices_[k].pixels8(), slices_[k].owner);  // (shared pixels: read in place, not copied)
}

void LiveSmoothing::abandon() {
  on_ = false;
  smoothed_store_.reset();
  row_range_store_.reset();
  counts_.reset();
  prefilter_.restart_gaussian();
  for (SliceRecord& r : slices_.slices) {
    r.clipped = {};
    if (r.stored()) intake_.drop_pixels(r);
  }
}

std::vector<float> LiveSmoothing::load(int j) {
  const std::size_t n = slices_.pixels();
  std::vector<float> v = prefilter_.filter().buffer(n);
  smoothed_store_->load(j, v.data(), n * sizeof(float));
  prefilter_.add_clip_deltas(j, slices_, v);
  return v;
}

void LiveSmoothing::let_go_of_stores(std::vector<std::unique_ptr<SliceStore>>& into) {
  for (auto* s : {&smoothed_store_, &row_range_store_}) {
    if (*s) into.push_back(std::move(*s));
  }
}

void LiveSmoothing::step_pass(threshold::StepAccumulator& acc) {
  struct Planned {
    threshold::RowSides sides;          // the restored rows on both sides
    std::vector<std::uint8_t> restored;  // the rows the clip restoration adds to
  };
  const int n = slices_.depth();
  const std::size_t w = std::size_t(slices_.grid.width), h = std::size_t(slices_.grid.height);
  std::vector<Planned> planned(static_cast<std::size_t>(n));  // slices j - 2 .. j + 2 while j is added
  std::vector<float> ranges(2 * h);
  auto planned_sides = [&](int i) -> const threshold::RowSides* {
    if (i < 0 || i >= n) return nullptr;
    Planned& p = planned[std::size_t(i)];
    if (p.sides.above.empty()) {
      row_range_store_->load(i, ranges.data(), ranges.size() * sizeof(float));
      p.sides = acc.row_sides(ranges.data(), ranges.data() + h);
      prefilter_.rows_restored(i, slices_, p.restored);
      for (std::size_t y = 0; y < h; ++y) {
        if (p.restored[y]) p.sides.above[y] = p.sides.below[y] = 1;
      }
    }
    return &p.sides;
  };
  std::vector<std::uint8_t> read;
  for (int j = 0; j < n; ++j) {
    acc.rows_read(j, planned_sides, read);
    Planned& p = planned[std::size_t(j)];
    // The restored rows too: their sides come from their values.
    for (std::size_t y = 0; y < h; ++y) read[y] |= p.restored[y];
    std::vector<float> v = acc.buffer_to_refill();
    if (v.size() != w * h) v = prefilter_.filter().buffer(w * h);
    for (std::size_t y = 0; y < h;) {  // each run of rows read in one load
      if (!read[y]) {
        ++y;
        continue;
      }
      std::size_t end = y + 1;
      while (end < h && read[end]) ++end;
      smoothed_store_->load_part(j, y * w * sizeof(float), v.data() + y * w, (end - y) * w * sizeof(float));
      y = end;
    }
    prefilter_.add_clip_deltas(j, slices_, v);
    threshold::RowSides sides = p.sides;  // (still planned with for j + 1 and j + 2)
    for (std::size_t y = 0; y < h; ++y) {
      if (p.restored[y]) acc.row_sides(v.data() + y * w, int(y), sides);
    }
    const SliceRecord& r = slices_[j];
    std::vector<float> spare = acc.add(r.z_um, r.smoothing_variance_z, std::move(v), std::move(sides));
    prefilter_.filter().recycle(spare);
    if (j >= 2) planned[std::size_t(j - 2)] = {};  // (slice j + 1 plans from j - 1 on)
  }
}

}  // namespace pinhole::processing::mc
