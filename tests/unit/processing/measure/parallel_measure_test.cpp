// The measurer's parallel mode (MeasureSettings::threads): the same bits as
// one thread for every prefilter, iso mode, arrival order, thread count and
// intake (slices copied or shared, or held for the auto iso in a SliceStore);
// final when the last push returns; live snapshots; shared slices let go of;
// bad thread counts; workers (threads and buffers) a measurer makes for
// itself or shares with others, buffers kept from one measurer for the next.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include "measure/measure_worker_parts.hpp"
#include "pinhole/processing/streaming_measurer.hpp"
#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::Phantom;
using testing::PhantomSpec;

// Several objects of different sizes, one cut by the border, one hollow
// (a cavity): every kind of join, shell and border the assembly has.
// photons > 0: photon noise (clipped at the top of the range in 8 bits).
Phantom field(int bits = 8, double photons = 0) {
  PhantomSpec spec;
  spec.bits = bits;
  spec.photons_at_plateau = photons;
  spec.width = 56;
  spec.height = 48;
  spec.depth = 36;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.25;
  std::mt19937_64 rng(8);
  std::vector<Ellipsoid> objects;
  Ellipsoid big;
  big.center_um = {4.0, 4.2, 4.6};
  big.semi_axes_um = {2.6, 1.8, 1.6};
  big.rotation = testing::random_rotation(rng);
  objects.push_back(big);
  Ellipsoid cavity = big;  // hollow: a cavity inside the big one
  cavity.semi_axes_um = {1.0, 0.8, 0.7};
  cavity.subtract = true;
  objects.push_back(cavity);
  for (auto [x, y, z, r] : {std::array<double, 4>{8.9, 2.0, 3.0, 0.9}, {9.5, 7.4, 6.5, 0.7},
                            {0.3, 8.5, 4.0, 1.0} /* cut by the border */}) {
    Ellipsoid e;
    e.center_um = {x, y, z};
    e.semi_axes_um = {r, r, r};
    objects.push_back(e);
  }
  return testing::render(spec, objects);
}

std::vector<std::vector<int>> arrival_orders(int depth) {
  std::vector<std::vector<int>> orders{testing::in_order(depth)};
  std::vector<int> reversed = testing::in_order(depth);
  std::reverse(reversed.begin(), reversed.end());
  orders.push_back(reversed);
  std::vector<int> dual_pass;
  for (int k = 0; k < depth; k += 2) dual_pass.push_back(k);
  for (int k = 1; k < depth; k += 2) dual_pass.push_back(k);
  orders.push_back(dual_pass);
  std::vector<int> shuffled = testing::in_order(depth);
  std::mt19937_64 rng(3);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  orders.push_back(shuffled);
  return orders;
}

struct Measured {
  MeasurementResult result;
  SurfaceMesh mesh;
};

enum class Intake { Copy, Shared };

// Slice k in a buffer of its own that only the measurer keeps: a read after
// the measurer let go of it is a use after free (the sanitizer builds).
std::shared_ptr<const std::vector<std::uint8_t>> own_copy(const Phantom& ph, int k, SliceView& view) {
  view = testing::view_of(ph, k);
  const auto* bytes = static_cast<const std::uint8_t*>(view.data);
  auto copy = std::make_shared<const std::vector<std::uint8_t>>(
      bytes, bytes + std::size_t(view.width) * view.height * (view.bits / 8));
  view.data = copy->data();
  return copy;
}

void push(StreamingMeasurer& m, const Phantom& ph, int k, Intake intake) {
  if (intake == Intake::Copy) {
    m.push(k, ph.z_um[k], testing::view_of(ph, k));
    return;
  }
  SliceView view;
  auto owner = own_copy(ph, k, view);
  m.push(k, ph.z_um[k], view, std::move(owner));
}

Measured measure_all(const Phantom& ph, MeasureSettings settings, const std::vector<int>& order,
                     Intake intake = Intake::Copy, std::unique_ptr<SliceStore> store = nullptr,
                     std::shared_ptr<MeasureWorkers> workers = nullptr) {
  settings.keep_mesh = true;
  StreamingMeasurer m(ph.grid, settings, std::move(store), std::move(workers));
  for (int k : order) push(m, ph, k, intake);
  // Final the moment the last push returns: nothing left to wait for.
  EXPECT_TRUE(m.complete());
  Measured out{m.result(), m.mesh()};
  EXPECT_EQ(out.result.slabs_measured, ph.grid.depth + 1);
  return out;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

void expect_same_bits(const Measured& a, const Measured& b) {
  ASSERT_EQ(a.result.objects.size(), b.result.objects.size());
  EXPECT_EQ(a.result.small_objects, b.result.small_objects);
  EXPECT_TRUE(same_bits(a.result.iso, b.result.iso));
  for (std::size_t i = 0; i < a.result.objects.size(); ++i) {
    const ObjectMeasurement& x = a.result.objects[i];
    const ObjectMeasurement& y = b.result.objects[i];
    EXPECT_TRUE(same_bits(x.volume_um3, y.volume_um3)) << "object " << i;
    EXPECT_TRUE(same_bits(x.enclosed_volume_um3, y.enclosed_volume_um3)) << "object " << i;
    EXPECT_TRUE(same_bits(x.area_um2, y.area_um2)) << "object " << i;
    EXPECT_TRUE(same_bits(x.volume_correction_um3, y.volume_correction_um3)) << "object " << i;
    EXPECT_TRUE(same_bits(x.area_correction_um2, y.area_correction_um2)) << "object " << i;
    EXPECT_TRUE(same_bits(x.centroid_um, y.centroid_um)) << "object " << i;
    EXPECT_TRUE(same_bits(x.bbox_min_um, y.bbox_min_um)) << "object " << i;
    EXPECT_TRUE(same_bits(x.bbox_max_um, y.bbox_max_um)) << "object " << i;
    EXPECT_EQ(x.voxels, y.voxels);
    EXPECT_EQ(x.touches_border, y.touches_border);
    EXPECT_EQ(x.closed, y.closed);
  }
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  ASSERT_EQ(a.mesh.triangles.size(), b.mesh.triangles.size());
  EXPECT_EQ(std::memcmp(a.mesh.vertices.data(), b.mesh.vertices.data(),
                        a.mesh.vertices.size() * sizeof(a.mesh.vertices[0])),
            0);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.mesh.triangle_object, b.mesh.triangle_object);
}

std::vector<MeasureSettings> every_pipeline(const Phantom& ph) {
  std::vector<MeasureSettings> all;
  MeasureSettings raw;
  raw.iso = 130;
  raw.prefilter = Prefilter::None;
  all.push_back(raw);
  MeasureSettings corrected = raw;  // slice edges paired across slabs, tiles folded
  corrected.blur_sigma_um = ph.blur_sigma_um;
  all.push_back(corrected);
  MeasureSettings median2d = raw;
  median2d.prefilter = Prefilter::Median2D;
  all.push_back(median2d);
  MeasureSettings median3d = raw;
  median3d.prefilter = Prefilter::Median3D;
  all.push_back(median3d);
  MeasureSettings recommended;  // auto iso, gaussian-3d, blur correction
  recommended.blur_sigma_um = ph.blur_sigma_um;
  all.push_back(recommended);
  MeasureSettings pass_one_iso = recommended;  // the level from every 2nd slice
  pass_one_iso.auto_iso_stride = 2;
  all.push_back(pass_one_iso);
  MeasureSettings midpoint = raw;
  midpoint.vertices = VertexMode::Midpoint;
  midpoint.ambiguity = AmbiguityMode::LargerVolume;
  all.push_back(midpoint);
  return all;
}

TEST(ParallelMeasure, EveryThreadCountGivesTheSameBitsAsOneThread) {
  const Phantom ph = field();
  const auto orders = arrival_orders(ph.grid.depth);
  for (const MeasureSettings& settings : every_pipeline(ph)) {
    SCOPED_TRACE(to_string(settings));
    const Measured serial = measure_all(ph, settings, orders[0]);
    ASSERT_GE(serial.result.objects.size(), 4u);
    for (int threads : {2, 3, 4}) {
      MeasureSettings parallel = settings;
      parallel.threads = threads;
      for (std::size_t o = 0; o < orders.size(); ++o) {
        for (Intake intake : {Intake::Copy, Intake::Shared}) {
          SCOPED_TRACE("threads " + std::to_string(threads) + ", order " + std::to_string(o) +
                       (intake == Intake::Shared ? ", shared slices" : ", copied slices"));
          expect_same_bits(serial, measure_all(ph, parallel, orders[o], intake));
        }
      }
    }
    expect_same_bits(serial, measure_all(ph, settings, orders[3], Intake::Shared));
  }
}

// A store that counts what passes through it (a test of the store cannot
// pass with the store left out): a spill store, or, like `pinhole measure`'s,
// one that keeps nothing and reads the pushed slices back from the stack.
class CountingStore final : public SliceStore {
 public:
  // live_keeps, when given, counts the slices kept by the stores another()
  // gives (a spill store only): live smoothing's smoothed slices and their
  // row ranges, two stores.
  CountingStore(int& keeps, int& loads, const Phantom* stack = nullptr, int* live_keeps = nullptr)
      : CountingStore(keeps, loads, stack ? nullptr : make_spill_store(::testing::TempDir()), stack, live_keeps) {}
  void keep(int k, const SliceView& slice) override {
    ++keeps_;
    if (inner_) inner_->keep(k, slice);
  }
  void load(int k, void* out, std::size_t bytes) override {
    ++loads_;
    if (inner_) return inner_->load(k, out, bytes);
    ASSERT_EQ(bytes, std::size_t(stack_->grid.width) * stack_->grid.height * (stack_->slices8.empty() ? 2 : 1));
    std::memcpy(out, testing::view_of(*stack_, k).data, bytes);
  }
  void load_part(int k, std::size_t offset, void* out, std::size_t bytes) override {
    ASSERT_TRUE(inner_) << "only a spill store loads parts";
    inner_->load_part(k, offset, out, bytes);
  }
  bool loads_pushed_slices() const override { return stack_ != nullptr; }
  std::unique_ptr<SliceStore> another() const override {
    if (!inner_) return nullptr;
    int& keeps = live_keeps_ ? *live_keeps_ : uncounted_;
    return std::unique_ptr<SliceStore>(new CountingStore(keeps, uncounted_, inner_->another(), nullptr, nullptr));
  }

 private:
  CountingStore(int& keeps, int& loads, std::unique_ptr<SliceStore> inner, const Phantom* stack, int* live_keeps)
      : inner_(std::move(inner)), stack_(stack), keeps_(keeps), loads_(loads), live_keeps_(live_keeps) {}
  std::unique_ptr<SliceStore> inner_;
  const Phantom* stack_;
  int &keeps_, &loads_;
  int* live_keeps_;
  mutable int uncounted_ = 0;
};

void expect_the_same_bits_with_a_store(const Phantom& ph) {
  const auto orders = arrival_orders(ph.grid.depth);
  std::vector<MeasureSettings> pipelines = every_pipeline(ph);
  for (Prefilter prefilter : {Prefilter::None, Prefilter::Median2D, Prefilter::Median3D}) {
    MeasureSettings plain_auto;  // the level's own passes over the store without a smoother
    plain_auto.prefilter = prefilter;
    pipelines.push_back(plain_auto);
  }
  for (const MeasureSettings& settings : pipelines) {
    SCOPED_TRACE(to_string(settings));
    const Measured in_memory = measure_all(ph, settings, orders[0]);
    for (int threads : {1, 2}) {
      MeasureSettings s = settings;
      s.threads = threads;
      for (std::size_t o = 0; o < orders.size(); ++o) {
        for (Intake intake : {Intake::Copy, Intake::Shared}) {
          const bool rereads = (o + std::size_t(threads) + (intake == Intake::Shared)) % 2 == 1;
          SCOPED_TRACE("threads " + std::to_string(threads) + ", order " + std::to_string(o) +
                       (intake == Intake::Shared ? ", shared slices" : ", copied slices") +
                       (rereads ? ", the stack read back" : ", a spill store"));
          int keeps = 0, loads = 0, live_keeps = 0;
          expect_same_bits(in_memory, measure_all(ph, s, orders[o], intake,
                                                  std::make_unique<CountingStore>(keeps, loads, rereads ? &ph : nullptr,
                                                                                  &live_keeps)));
          // Live smoothing (gaussian-3d, auto iso from every slice, a spill
          // store): in z order every slice is smoothed as it comes; in any
          // other order it stops at the first slice out of order.
          const bool live = !settings.iso && settings.prefilter == Prefilter::Gaussian3D &&
                            settings.auto_iso_stride == 1 && !rereads;
          if (o == 0) {
            EXPECT_EQ(live_keeps, live ? 2 * ph.grid.depth : 0);
          } else {
            EXPECT_LT(live_keeps, 2 * ph.grid.depth);
          }
          // Each slice kept is read back once to be measured, and sample
          // slices more for the level. What is kept: with a numeric level,
          // what arrives with no neighbour (in z order only the first
          // slice; the dual pass's pass 1); with auto, also every slice
          // before the level resolves (in z order all before the last
          // sample slice). Live, the smoothed slices are read from the
          // other store, and with 8-bit slices the level's classes are
          // counted as they come: only the first slice is read back, once
          // the second gives the z step (the rest are kept in case the
          // slices stop coming in z order).
          if (live && o == 0 && !ph.slices8.empty()) {
            EXPECT_EQ(loads, 1);
          } else {
            EXPECT_GE(loads, keeps);
          }
          const int stride = settings.auto_iso_stride, last_sample = (ph.grid.depth - 1) / stride * stride;
          if (o == 0) {
            EXPECT_EQ(keeps, settings.iso ? 1 : last_sample);
          }
          if (o == 2) {
            EXPECT_GE(keeps, ph.grid.depth / 2 - 1);
          }
        }
      }
    }
  }
}

TEST(ParallelMeasure, SlicesHeldInAStoreGiveTheSameBits) {
  {
    SCOPED_TRACE("noise-free, 8 bits");
    expect_the_same_bits_with_a_store(field());
  }
  {
    SCOPED_TRACE("20 photons, 8 bits (clipped plateau voxels)");
    expect_the_same_bits_with_a_store(field(8, 20));
  }
  {
    SCOPED_TRACE("200 photons, 16 bits");
    expect_the_same_bits_with_a_store(field(16, 200));
  }
}

TEST(ParallelMeasure, SharedSlicesAreLetGoOfOnceMeasured) {
  const Phantom ph = field();
  for (const auto& [prefilter, threads] : {std::pair{Prefilter::None, 1}, std::pair{Prefilter::Gaussian3D, 1},
                                           std::pair{Prefilter::Gaussian3D, 2}, std::pair{Prefilter::Gaussian3D, 3}}) {
    SCOPED_TRACE("threads " + std::to_string(threads) + ", " + std::string(to_string(prefilter)));
    MeasureSettings settings;
    settings.iso = 130;
    settings.threads = threads;
    settings.prefilter = prefilter;
    StreamingMeasurer m(ph.grid, settings);
    std::vector<std::weak_ptr<const std::vector<std::uint8_t>>> kept;
    std::size_t most_alive = 0;
    for (int k = 0; k < ph.grid.depth; ++k) {
      SliceView view;
      auto owner = own_copy(ph, k, view);
      kept.push_back(owner);
      m.push(k, ph.z_um[k], view, std::move(owner));
      const auto alive = std::count_if(kept.begin(), kept.end(), [](const auto& w) { return !w.expired(); });
      most_alive = std::max(most_alive, std::size_t(alive));
    }
    // In z order one thread holds the newest slice and its neighbour at most,
    // or, with gaussian-3d, the smoother's window: the slices within 3 sigma_z
    // on both sides of the slice it finishes, which it reads in place; more
    // threads hold the slices of the tasks in flight, a bounded number.
    if (threads == 1) {
      int reach = 0;  // slices within 3 sigma_z above a slice, in the middle of the stack
      const int mid = ph.grid.depth / 2;
      while (ph.z_um[std::size_t(mid + reach + 1)] - ph.z_um[std::size_t(mid)] <= 3 * settings.gaussian_sigma_um[2]) ++reach;
      EXPECT_LE(most_alive, prefilter == Prefilter::None ? 2u : std::size_t(2 * reach + 1));
    }
    EXPECT_LT(most_alive, std::size_t(ph.grid.depth));
    // Complete: every slice measured, none kept.
    for (std::size_t k = 0; k < kept.size(); ++k) EXPECT_TRUE(kept[k].expired()) << "slice " << k;
  }
}

TEST(ParallelMeasure, SharedSlicesAreCopiedWhenTheyMustBe) {
  // The 2-D median keeps its output, not the input; strided rows are packed.
  const Phantom ph = field();
  MeasureSettings settings;
  settings.iso = 130;
  settings.prefilter = Prefilter::Median2D;
  const Measured copied = measure_all(ph, settings, testing::in_order(ph.grid.depth));
  StreamingMeasurer m(ph.grid, settings);
  for (int k = 0; k < ph.grid.depth; ++k) {
    SliceView view;
    auto owner = own_copy(ph, k, view);
    std::weak_ptr<const std::vector<std::uint8_t>> watch = owner;
    m.push(k, ph.z_um[k], view, std::move(owner));
    EXPECT_TRUE(watch.expired()) << "slice " << k;
  }
  EXPECT_TRUE(same_bits(copied.result.objects.at(0).volume_um3, m.result().objects.at(0).volume_um3));

  settings.prefilter = Prefilter::None;
  const Measured packed = measure_all(ph, settings, testing::in_order(ph.grid.depth));
  StreamingMeasurer strided(ph.grid, settings);
  for (int k = 0; k < ph.grid.depth; ++k) {
    SliceView view = testing::view_of(ph, k);
    const std::size_t row = std::size_t(view.width), stride = row + 5;
    auto rows = std::make_shared<std::vector<std::uint8_t>>(stride * view.height, 0xEE);
    for (int y = 0; y < view.height; ++y) {
      std::memcpy(rows->data() + stride * y, static_cast<const std::uint8_t*>(view.data) + row * y, row);
    }
    view.data = rows->data();
    view.row_stride_bytes = stride;
    std::weak_ptr<std::vector<std::uint8_t>> watch = rows;
    strided.push(k, ph.z_um[k], view, std::move(rows));
    EXPECT_TRUE(watch.expired()) << "slice " << k;
  }
  EXPECT_TRUE(same_bits(packed.result.objects.at(0).volume_um3, strided.result().objects.at(0).volume_um3));

  StreamingMeasurer fresh(ph.grid, settings);
  EXPECT_THROW(fresh.push(0, ph.z_um[0], testing::view_of(ph, 0), nullptr), std::invalid_argument);
}

TEST(ParallelMeasure, LiveSnapshotsEqualOneThreadsAtEveryPush) {
  const Phantom ph = field();
  MeasureSettings serial_settings;
  serial_settings.iso = 130;
  serial_settings.blur_sigma_um = ph.blur_sigma_um;
  MeasureSettings parallel_settings = serial_settings;
  parallel_settings.threads = 2;
  StreamingMeasurer serial(ph.grid, serial_settings), parallel(ph.grid, parallel_settings);
  const std::vector<int> dual_pass = arrival_orders(ph.grid.depth)[2];
  for (int k : dual_pass) {
    serial.push(k, ph.z_um[k], testing::view_of(ph, k));
    parallel.push(k, ph.z_um[k], testing::view_of(ph, k));
    const MeasurementResult a = serial.snapshot(), b = parallel.snapshot();
    ASSERT_EQ(a.slabs_measured, b.slabs_measured) << "after slice " << k;
    ASSERT_EQ(a.objects.size(), b.objects.size()) << "after slice " << k;
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_TRUE(same_bits(a.objects[i].volume_um3, b.objects[i].volume_um3));
      EXPECT_TRUE(same_bits(a.objects[i].area_um2, b.objects[i].area_um2));
      EXPECT_EQ(a.objects[i].closed, b.objects[i].closed);
    }
  }
}

// One ellipsoid in a 16-bit stack (plateau 3000 over a background of 100).
Phantom sixteen_bit(int width, int height, int depth, std::array<double, 3> center_um,
                    std::array<double, 3> semi_axes_um) {
  PhantomSpec spec;
  spec.width = width;
  spec.height = height;
  spec.depth = depth;
  spec.bits = 16;
  spec.plateau = 3000;
  spec.background = 100;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.25;
  Ellipsoid e;
  e.center_um = center_um;
  e.semi_axes_um = semi_axes_um;
  return testing::render(spec, {e});
}

TEST(ParallelMeasure, SixteenBitStacksToo) {
  const Phantom ph = sixteen_bit(40, 40, 28, {3.9, 3.8, 3.6}, {2.1, 1.6, 1.4});
  MeasureSettings settings;
  settings.blur_sigma_um = ph.blur_sigma_um;
  const Measured serial = measure_all(ph, settings, testing::in_order(ph.grid.depth));
  settings.threads = 2;
  for (const auto& order : arrival_orders(ph.grid.depth)) {
    expect_same_bits(serial, measure_all(ph, settings, order));
  }
}

TEST(ParallelMeasure, BuffersLeftByAnotherStackGiveTheSameBits) {
  // Shared workers keep the parallel mode's buffers from one measurer for
  // the next: one left by a stack of another size, depth or bit depth is
  // reshaped, not read as it was.
  const Phantom wide = field(8, 400);
  const Phantom narrow = sixteen_bit(31, 37, 19, {1.6, 1.9, 2.1}, {1.2, 1.0, 0.9});
  MeasureSettings settings;
  settings.blur_sigma_um = wide.blur_sigma_um;
  const Measured wide_serial = measure_all(wide, settings, testing::in_order(wide.grid.depth));
  const Measured narrow_serial = measure_all(narrow, settings, testing::in_order(narrow.grid.depth));
  settings.threads = 2;
  const auto workers = std::make_shared<MeasureWorkers>();
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    expect_same_bits(wide_serial,
                     measure_all(wide, settings, testing::in_order(wide.grid.depth), Intake::Copy, nullptr, workers));
    expect_same_bits(narrow_serial, measure_all(narrow, settings, testing::in_order(narrow.grid.depth),
                                                Intake::Copy, nullptr, workers));
  }
}

TEST(ParallelMeasure, SharedWorkersKeepTheBuffersAMeasurerLetGoOf) {
  const Phantom ph = field();
  MeasureSettings settings;
  settings.iso = 130;
  settings.threads = 2;
  const auto workers = std::make_shared<MeasureWorkers>();
  auto kept_bytes = [&] {
    std::size_t bytes = 0;
    for (int slot = 0; slot < runtime::BufferReserve<mc::PreparedSlice>::kSlots; ++slot) {
      bytes += workers->parts().prepared.bytes(slot) + workers->parts().slabs.bytes(slot);
    }
    return bytes;
  };
  EXPECT_EQ(kept_bytes(), 0u);
  measure_all(ph, settings, testing::in_order(ph.grid.depth), Intake::Copy, nullptr, workers);
  const std::size_t after_one = kept_bytes();
  EXPECT_GT(after_one, 0u);  // for the next measurer
  // Bounded however many measurers follow: each kind at most kReserveBytesPerSlot
  // for each thread slot that gave buffers back (the caller's and the pool's one).
  const std::size_t bound = 2 * std::size_t(settings.threads) * mc::kReserveBytesPerSlot;
  EXPECT_LE(after_one, bound);
  for (int i = 0; i < 6; ++i) {
    measure_all(ph, settings, testing::in_order(ph.grid.depth), Intake::Copy, nullptr, workers);
    EXPECT_LE(kept_bytes(), bound) << "after " << i + 2 << " measurers";
  }
}

TEST(ParallelMeasure, DestroyedWithWorkInFlight) {
  // The measurer waits for its queued tasks before the slices they read go
  // away; its own workers go with it, shared ones live on (checked by the
  // sanitizer builds).
  const Phantom ph = field();
  const auto shared = std::make_shared<MeasureWorkers>();
  for (const auto& workers : {std::shared_ptr<MeasureWorkers>(), shared}) {
    for (int stop : {1, 5, ph.grid.depth / 2, ph.grid.depth - 1}) {
      MeasureSettings settings;
      settings.iso = 130;
      settings.threads = 3;
      settings.blur_sigma_um = ph.blur_sigma_um;
      StreamingMeasurer m(ph.grid, settings, nullptr, workers);
      for (int k = 0; k < stop; ++k) m.push(k, ph.z_um[k], testing::view_of(ph, k));
      EXPECT_FALSE(m.complete());
    }
  }
  EXPECT_EQ(shared.use_count(), 1);  // no measurer holds it any more
}

TEST(ParallelMeasure, MeasurersOnSeveralThreadsShareOneWorkers) {
  // Measurers given the same workers queue on one pool, and a measurer that
  // would wait runs whatever task is oldest, another's too: four scans
  // measured at once, with different thread counts and pipelines, still give
  // one thread's bits each.
  const Phantom ph = field();
  const std::vector<MeasureSettings> pipelines = every_pipeline(ph);
  const std::vector<int> order = arrival_orders(ph.grid.depth)[2];
  std::vector<Measured> serial;
  for (int i = 0; i < 4; ++i) serial.push_back(measure_all(ph, pipelines[std::size_t(i) % pipelines.size()], order));
  std::vector<Measured> parallel(4);
  const auto workers = std::make_shared<MeasureWorkers>();
  std::vector<std::thread> scans;
  for (int i = 0; i < 4; ++i) {
    scans.emplace_back([&, i] {
      MeasureSettings settings = pipelines[std::size_t(i) % pipelines.size()];
      settings.threads = 2 + i % 3;
      for (int repeat = 0; repeat < 3; ++repeat) {
        parallel[std::size_t(i)] = measure_all(ph, settings, order, Intake::Shared, nullptr, workers);
      }
    });
  }
  for (std::thread& t : scans) t.join();
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    expect_same_bits(serial[std::size_t(i)], parallel[std::size_t(i)]);
  }
}

TEST(ParallelMeasure, ThreadCountOutOfRangeIsRefused) {
  const Phantom ph = field();
  for (int threads : {0, -1, 65}) {
    MeasureSettings settings;
    settings.threads = threads;
    try {
      StreamingMeasurer m(ph.grid, settings);
      ADD_FAILURE() << "threads " << threads << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("threads must be in [1, 64]"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
