// Streaming measurer of binary stacks: 26-connected components labelled on
// runs, two slices at a time, with each component's crossings per line family.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "binary/bit_slice.hpp"
#include "pinhole/processing/binary_area.hpp"

namespace pinhole::processing {

namespace {

// What an object sums while it is being found.
struct Tally {
  std::uint64_t voxels = 0;
  std::array<std::int64_t, 3> sum{};  // of voxel indices x, y, z
  std::array<int, 3> lo{}, hi{};
  std::int64_t first = 0;  // raster index of its first voxel
  int last_z = 0;
  bool border = false;
  std::array<std::int64_t, kLineFamilies> crossings{};

  void add(const Tally& o) {
    voxels += o.voxels;
    for (int a = 0; a < 3; ++a) {
      sum[a] += o.sum[a];
      lo[a] = std::min(lo[a], o.lo[a]);
      hi[a] = std::max(hi[a], o.hi[a]);
    }
    first = std::min(first, o.first);
    last_z = std::max(last_z, o.last_z);
    border = border || o.border;
    for (int f = 0; f < kLineFamilies; ++f) crossings[f] += o.crossings[f];
  }
};

}  // namespace

struct BinaryMeasurer::Impl {
  Grid grid;
  VoxelSize voxel;
  BinaryMeasureSettings settings;
  std::uint32_t threshold = 1;
  AreaRule rule{};
  binary::BitSlice prev, cur;
  int received = 0;
  // Union-find over the labels of prev (0 .. prev_labels - 1) and cur (after).
  std::vector<std::int32_t> parent;
  std::vector<Tally> tally;
  std::vector<std::uint8_t> done;
  int prev_labels = 0;
  std::vector<Tally> finished;

  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;
    tally[a].add(tally[b]);
  }

  void label_runs(int z);
  void count_crossings();
  void finish_objects(int z);
  void renumber();
  // Slice z is in cur (z == depth: the empty slice past the stack).
  void step(int z) {
    label_runs(z);
    count_crossings();
    finish_objects(z);
    renumber();
  }
};

void BinaryMeasurer::Impl::label_runs(int z) {
  const int w = grid.width, h = grid.height;
  for (int y = 0; y < cur.height; ++y) {
    for (int r = cur.row_begin[y]; r < cur.row_begin[y + 1]; ++r) {
      binary::BitSlice::Run& run = cur.runs[r];
      const int id = static_cast<int>(parent.size());
      run.label = id;
      parent.push_back(id);
      done.push_back(0);
      Tally t;
      const std::int64_t n = run.end - run.begin;
      t.voxels = static_cast<std::uint64_t>(n);
      t.sum = {(std::int64_t{run.begin} + run.end - 1) * n / 2, std::int64_t{y} * n,
               std::int64_t{z} * n};
      t.lo = {run.begin, y, z};
      t.hi = {run.end - 1, y, z};
      t.first = (std::int64_t{z} * h + y) * w + run.begin;
      t.last_z = z;
      t.border =
          run.begin == 0 || run.end == w || y == 0 || y == h - 1 || z == 0 || z == grid.depth - 1;
      tally.push_back(t);
      // 26-connected: runs of the rows above (this slice) and y - 1 .. y + 1
      // (the previous one) that overlap [begin - 1, end + 1).
      auto join = [&](const binary::BitSlice& s, int row) {
        if (s.row_empty(row)) return;
        const binary::BitSlice::Run* first = s.runs.data() + s.row_begin[row];
        const binary::BitSlice::Run* last = s.runs.data() + s.row_begin[row + 1];
        first = std::partition_point(first, last, [&](const auto& o) { return o.end < run.begin; });
        for (; first != last && first->begin <= run.end; ++first) unite(id, first->label);
      };
      join(cur, y - 1);
      for (int dy = -1; dy <= 1; ++dy) join(prev, y + dy);
    }
  }
}

namespace {

// Finds the runs of a row holding in-voxels at increasing x.
class RunCursor {
 public:
  RunCursor(const binary::BitSlice& s, int y)
      : run_(s.runs.data() + (s.row_empty(y) ? 0 : s.row_begin[y])) {}
  std::int32_t label_at(int x) {
    while (run_->end <= x) ++run_;
    return run_->label;
  }

 private:
  const binary::BitSlice::Run* run_;
};

}  // namespace

void BinaryMeasurer::Impl::count_crossings() {
  const auto& families = line_families();
  const std::vector<std::uint64_t> zeros(cur.words, 0);
  auto row_words = [&](const binary::BitSlice& s, int y) {
    return y < 0 || y >= s.height ? zeros.data()
                                  : s.bits.data() + static_cast<std::size_t>(y) * s.words;
  };
  for (int f = 0; f < kLineFamilies; ++f) {
    const LatticeStep step = families[f];
    // From voxel p of `from` to p + step in cur.
    const binary::BitSlice& from = step.dz ? prev : cur;
    for (int y = -2; y < cur.height + 2; ++y) {
      const int y2 = y + step.dy;
      const bool empty1 = from.row_empty(y), empty2 = cur.row_empty(y2);
      if (empty1 && empty2) continue;
      // Crossings lie where either row has runs (x of `from`).
      int lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
      if (!empty1) {
        lo = from.runs[from.row_begin[y]].begin;
        hi = from.runs[from.row_begin[y + 1] - 1].end;
      }
      if (!empty2) {
        lo = std::min(lo, cur.runs[cur.row_begin[y2]].begin - step.dx);
        hi = std::max(hi, cur.runs[cur.row_begin[y2 + 1] - 1].end - step.dx);
      }
      const std::uint64_t* a_row = row_words(from, y);
      const std::uint64_t* b_row = row_words(cur, y2);
      RunCursor a_runs(from, y), b_runs(cur, y2);
      const int first = (lo + binary::BitSlice::kFrontBits) / 64;
      const int last = (hi - 1 + binary::BitSlice::kFrontBits) / 64;
      for (int i = first; i <= last; ++i) {
        const std::uint64_t a = a_row[i];
        // Bits 64 i + dx ... of row y2: the words are padded so that i +- 1 exist.
        const std::uint64_t b = step.dx == 0 ? b_row[i]
                                : step.dx > 0
                                    ? (b_row[i] >> step.dx) | (b_row[i + 1] << (64 - step.dx))
                                    : (b_row[i] << -step.dx) | (b_row[i - 1] >> (64 + step.dx));
        for (std::uint64_t cross = a ^ b; cross; cross &= cross - 1) {
          const int bit = std::countr_zero(cross);
          const int x = 64 * i + bit - binary::BitSlice::kFrontBits;
          const int label = (a >> bit) & 1 ? a_runs.label_at(x) : b_runs.label_at(x + step.dx);
          ++tally[find(label)].crossings[f];
        }
      }
    }
  }
}

void BinaryMeasurer::Impl::finish_objects(int z) {
  // An object of the previous slice that did not reach this one is complete:
  // its last crossings (into this slice) are counted.
  for (int i = 0; i < prev_labels; ++i) {
    const int root = find(i);
    if (tally[root].last_z < z && !done[root]) {
      done[root] = 1;
      finished.push_back(tally[root]);
    }
  }
}

void BinaryMeasurer::Impl::renumber() {
  std::vector<std::int32_t> compact(parent.size(), -1);
  std::vector<Tally> live;
  for (auto& run : cur.runs) {
    const int root = find(run.label);
    if (compact[root] < 0) {
      compact[root] = static_cast<std::int32_t>(live.size());
      live.push_back(tally[root]);
    }
    run.label = compact[root];
  }
  tally = std::move(live);
  parent.resize(tally.size());
  std::iota(parent.begin(), parent.end(), 0);
  done.assign(tally.size(), 0);
  prev_labels = static_cast<int>(tally.size());
  std::swap(prev, cur);
}

BinaryMeasurer::BinaryMeasurer(Grid grid, double step_z_um, BinaryMeasureSettings settings)
    : impl_(std::make_unique<Impl>()) {
  if (grid.width < 1 || grid.height < 1 || grid.depth < 1) {
    throw std::invalid_argument("binary measurer: the grid is empty");
  }
  impl_->voxel = {grid.pixel_x_um, grid.pixel_y_um, step_z_um};
  for (double d : impl_->voxel) {
    if (!(std::isfinite(d) && d > 0))
      throw std::invalid_argument("binary measurer: voxel size must be positive");
  }
  if (!std::isfinite(settings.level))
    throw std::invalid_argument("binary measurer: the level must be finite");
  impl_->grid = grid;
  impl_->settings = settings;
  // Pixels are integers: v >= level exactly when v >= ceil(level).
  impl_->threshold =
      static_cast<std::uint32_t>(std::clamp(std::ceil(settings.level), 0.0, 65536.0));
  impl_->rule = area_rule(impl_->voxel, settings.method);
  impl_->prev.reset(grid.width, grid.height);
  impl_->cur.reset(grid.width, grid.height);
}

BinaryMeasurer::~BinaryMeasurer() = default;
BinaryMeasurer::BinaryMeasurer(BinaryMeasurer&&) noexcept = default;
BinaryMeasurer& BinaryMeasurer::operator=(BinaryMeasurer&&) noexcept = default;

void BinaryMeasurer::push(int grid_index, const SliceView& slice) {
  Impl& m = *impl_;
  if (grid_index != m.received || grid_index >= m.grid.depth) {
    throw std::invalid_argument(
        "binary measurer: slice " + std::to_string(grid_index) + " pushed, expected " +
        (m.received < m.grid.depth ? std::to_string(m.received) : "none (complete)"));
  }
  if (slice.width != m.grid.width || slice.height != m.grid.height) {
    throw std::invalid_argument("binary measurer: slice " + std::to_string(grid_index) + " is " +
                                std::to_string(slice.width) + "x" + std::to_string(slice.height) +
                                ", the grid " + std::to_string(m.grid.width) + "x" +
                                std::to_string(m.grid.height));
  }
  if (slice.bits != 8 && slice.bits != 16) {
    throw std::invalid_argument("binary measurer: slices must have 8 or 16 bits");
  }
  binary::classify(slice, m.threshold, m.cur);
  m.step(grid_index);
  ++m.received;
  if (m.received == m.grid.depth) {
    m.cur.reset(m.grid.width, m.grid.height);  // the background past the last slice
    m.step(m.grid.depth);
  }
}

bool BinaryMeasurer::complete() const {
  return impl_->received == impl_->grid.depth;
}

BinaryMeasurement BinaryMeasurer::result() const {
  if (!complete()) throw std::logic_error("binary measurer: result() before the last slice");
  const Impl& m = *impl_;
  BinaryMeasurement out;
  out.level = m.settings.level;
  out.method = m.settings.method;
  out.rule = m.rule;
  std::vector<Tally> objects = m.finished;
  std::sort(objects.begin(), objects.end(),
            [](const Tally& a, const Tally& b) { return a.first < b.first; });
  const double voxel_volume = m.voxel[0] * m.voxel[1] * m.voxel[2];
  for (const Tally& t : objects) {
    BinaryObject o;
    o.voxels = t.voxels;
    o.volume_um3 = static_cast<double>(t.voxels) * voxel_volume;
    if (o.volume_um3 < m.settings.min_object_um3) {
      ++out.small_objects;
      continue;
    }
    o.id = static_cast<int>(out.objects.size()) + 1;
    for (int f = 0; f < kLineFamilies; ++f)
      o.area_um2 += m.rule[f] * static_cast<double>(t.crossings[f]);
    for (int a = 0; a < 3; ++a) {
      o.centroid_um[a] = static_cast<double>(t.sum[a]) / static_cast<double>(t.voxels) * m.voxel[a];
      o.bbox_min_um[a] = (t.lo[a] - 0.5) * m.voxel[a];
      o.bbox_max_um[a] = (t.hi[a] + 0.5) * m.voxel[a];
    }
    o.touches_border = t.border;
    o.crossings = t.crossings;
    out.objects.push_back(o);
  }
  return out;
}

}  // namespace pinhole::processing
