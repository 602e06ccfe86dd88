// The streaming measurer: arrival-order independence, streaming behaviour,
// objects, borders, cavities, geometry corrections and bad input.

#include "pinhole/processing/streaming_measurer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "filters/slice_smoother.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "support/measure_phantom.hpp"
#include "threshold/step_contrast.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::measure;
using testing::Phantom;
using testing::PhantomSpec;
using testing::render;
using ::testing::HasSubstr;

PhantomSpec small_spec() {
  PhantomSpec s;
  s.width = 40;
  s.height = 36;
  s.depth = 30;
  s.psf_sigma_xy_um = 0.1;
  s.psf_sigma_z_um = 0.2;
  return s;
}

Ellipsoid ball(double x, double y, double z, double r) {
  Ellipsoid e;
  e.center_um = {x, y, z};
  e.semi_axes_um = {r, r, r};
  return e;
}

// The unfiltered surface at the phantoms' half maximum: these tests check
// the surface itself, not the default smoothing.
MeasureSettings iso130() {
  MeasureSettings s;
  s.iso = 130;
  s.prefilter = Prefilter::None;
  return s;
}

void expect_bit_identical(const MeasurementResult& a, const MeasurementResult& b) {
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const auto& x = a.objects[i];
    const auto& y = b.objects[i];
    EXPECT_EQ(std::memcmp(&x.volume_um3, &y.volume_um3, sizeof(double)), 0) << i;
    EXPECT_EQ(std::memcmp(&x.enclosed_volume_um3, &y.enclosed_volume_um3, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&x.area_um2, &y.area_um2, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(x.centroid_um.data(), y.centroid_um.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(x.bbox_min_um.data(), y.bbox_min_um.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(x.bbox_max_um.data(), y.bbox_max_um.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(x.voxels, y.voxels);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.touches_border, y.touches_border);
  }
}

TEST(StreamingMeasurer, ArrivalOrderDoesNotChangeABit) {
  PhantomSpec spec = small_spec();
  Ellipsoid e;
  e.center_um = {3.9, 3.4, 3.9};
  e.semi_axes_um = {2.2, 1.5, 1.2};
  std::mt19937_64 rng(11);
  e.rotation = testing::random_rotation(rng);
  const Phantom ph = render(spec, {e, ball(6.5, 5.8, 6.0, 0.6)});
  const int d = ph.grid.depth;
  MeasureSettings corrected = iso130();  // with the curvature's slice edges paired late
  corrected.blur_sigma_um = ph.blur_sigma_um;
  MeasureSettings smoothed = corrected;  // slices finished by the 3-D look-ahead
  smoothed.prefilter = Prefilter::Gaussian3D;
  MeasureSettings smoothed_auto = smoothed;
  smoothed_auto.iso.reset();
  for (MeasureSettings settings :
       {iso130(), MeasureSettings{}, corrected, smoothed, smoothed_auto}) {  // numeric, auto iso
    const MeasurementResult in_order = measure(ph, settings);
    ASSERT_EQ(in_order.objects.size(), 2u);
    std::vector<int> reversed = testing::in_order(d);
    std::reverse(reversed.begin(), reversed.end());
    std::vector<int> dual_pass;
    for (int k = 0; k < d; k += 2) dual_pass.push_back(k);
    for (int k = 1; k < d; k += 2) dual_pass.push_back(k);
    expect_bit_identical(in_order, measure(ph, settings, reversed));
    expect_bit_identical(in_order, measure(ph, settings, dual_pass));
    for (int seed = 0; seed < 5; ++seed) {
      std::vector<int> shuffled = testing::in_order(d);
      std::mt19937_64 r(seed);
      std::shuffle(shuffled.begin(), shuffled.end(), r);
      expect_bit_identical(in_order, measure(ph, settings, shuffled));
    }
  }
}

TEST(StreamingMeasurer, SlabsAreMeasuredAsSoonAsBothSlicesArrive) {
  const Phantom ph = render(small_spec(), {ball(3.9, 3.5, 3.9, 1.5)});
  const int d = ph.grid.depth;
  StreamingMeasurer m(ph.grid, iso130());
  // Pass 1: even slices. No slab of the final grid has both slices yet, except
  // none: slab -1 needs slice 0 and the z of slice 1.
  for (int k = 0; k < d; k += 2) m.push(k, ph.z_um[k], testing::view_of(ph, k));
  auto live = m.snapshot();
  EXPECT_EQ(live.slabs_measured, 0);
  EXPECT_FALSE(live.final);
  EXPECT_EQ(live.slabs_total, d + 1);
  // Pass 2: each odd slice completes two slabs.
  m.push(1, ph.z_um[1], testing::view_of(ph, 1));
  EXPECT_EQ(m.snapshot().slabs_measured, 3);  // slabs -1, 0, 1
  for (int k = 3; k < d; k += 2) m.push(k, ph.z_um[k], testing::view_of(ph, k));
  EXPECT_TRUE(m.complete());
  const auto final_result = m.result();
  EXPECT_EQ(final_result.slabs_measured, d + 1);
  EXPECT_TRUE(final_result.final);
  ASSERT_EQ(final_result.objects.size(), 1u);
  EXPECT_TRUE(final_result.objects[0].closed);
}

TEST(StreamingMeasurer, LiveSnapshotsMarkObjectsOpenUntilTheirSlabsAreDone) {
  const Phantom ph = render(small_spec(), {ball(3.9, 3.5, 2.5, 1.2), ball(3.9, 3.5, 6.2, 0.8)});
  StreamingMeasurer m(ph.grid, iso130());
  for (int k = 0; k < 17; ++k) m.push(k, ph.z_um[k], testing::view_of(ph, k));
  EXPECT_THROW(m.result(), std::logic_error);
  const auto live = m.snapshot();
  // The lower ball (z 1.3..3.7 um = slices 5..14) is complete; the upper one
  // (z 5.4..7.0 = slices 21..26) is not seen yet.
  ASSERT_EQ(live.objects.size(), 1u);
  EXPECT_TRUE(live.objects[0].closed);
  for (int k = 17; k < 23; ++k) m.push(k, ph.z_um[k], testing::view_of(ph, k));
  const auto live2 = m.snapshot();
  ASSERT_EQ(live2.objects.size(), 2u);
  EXPECT_TRUE(live2.objects[0].closed);
  EXPECT_FALSE(live2.objects[1].closed);
}

TEST(StreamingMeasurer, SeparateObjectsAreMeasuredSeparatelyInDeterministicOrder) {
  PhantomSpec spec = small_spec();
  spec.width = 70;
  spec.psf_sigma_xy_um = spec.psf_sigma_z_um = 0;  // partial volume only: no blur bias
  const Phantom ph =
      render(spec, {ball(10.0, 3.5, 4.0, 1.5), ball(3.5, 3.5, 4.0, 1.2), ball(6.8, 3.5, 3.0, 0.9)});
  const auto r = measure(ph, iso130());
  ASSERT_EQ(r.objects.size(), 3u);
  // Ordered by the first voxel (z, then y, x): lowest bottom first.
  const double x[] = {6.8, 10.0, 3.5}, radii[] = {0.9, 1.5, 1.2};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.objects[i].centroid_um[0], x[i], 0.01) << i;
    const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(radii[i], 3);
    EXPECT_NEAR(r.objects[i].volume_um3 / v, 1.0, 0.06) << i;  // 5-8 voxels across
    EXPECT_EQ(r.objects[i].id, i + 1);
    EXPECT_FALSE(r.objects[i].touches_border);
    EXPECT_NEAR(r.objects[i].sphericity, 1.0, 0.02);
    // Each alone gives the same numbers as in company.
    const auto alone = measure(render(spec, {ball(x[i], 3.5, i == 0 ? 3.0 : 4.0, radii[i])}), iso130());
    ASSERT_EQ(alone.objects.size(), 1u);
    EXPECT_NEAR(alone.objects[0].volume_um3, r.objects[i].volume_um3, 1e-9);
    EXPECT_NEAR(alone.objects[0].area_um2, r.objects[i].area_um2, 1e-9);
  }
  // min_object_um3 drops the smallest one from the list, counted.
  MeasureSettings s = iso130();
  s.min_object_um3 = 4.0;  // between 3.05 and 7.2 um3
  const auto filtered = measure(ph, s);
  EXPECT_EQ(filtered.objects.size(), 2u);
  EXPECT_EQ(filtered.small_objects, 1);
  EXPECT_EQ(filtered.objects[0].id, 1);
}

TEST(StreamingMeasurer, ObjectCutByTheStackBorderClosesAndIsFlagged) {
  // A ball centred on the x = 0 edge and one through the top slice.
  const Phantom ph = render(small_spec(), {ball(0.0, 3.5, 3.9, 1.5), ball(4.5, 3.5, 7.6, 1.0)});
  const auto r = measure(ph, iso130());
  ASSERT_EQ(r.objects.size(), 2u);
  for (const auto& o : r.objects) {
    EXPECT_TRUE(o.touches_border);
    EXPECT_TRUE(o.closed);
    EXPECT_GT(o.volume_um3, 0);
  }
  // Roughly half the x-cut ball is inside the field.
  const auto& cut = r.objects[0].centroid_um[0] < 1 ? r.objects[0] : r.objects[1];
  const double half = 0.5 * 4.0 / 3.0 * std::numbers::pi * std::pow(1.5, 3);
  EXPECT_NEAR(cut.volume_um3 / half, 1.0, 0.15);
}

TEST(StreamingMeasurer, HollowShellEnclosesMoreThanItsMaterial) {
  Ellipsoid outer = ball(3.9, 3.5, 3.9, 2.0);
  Ellipsoid inner = ball(3.9, 3.5, 3.9, 1.2);
  inner.subtract = true;
  const Phantom ph = render(small_spec(), {outer, inner});
  const auto r = measure(ph, iso130());
  ASSERT_EQ(r.objects.size(), 1u);
  const auto& o = r.objects[0];
  const double v_outer = 4.0 / 3.0 * std::numbers::pi * 8.0;
  const double v_inner = 4.0 / 3.0 * std::numbers::pi * std::pow(1.2, 3);
  EXPECT_GT(o.enclosed_volume_um3, o.volume_um3);
  EXPECT_NEAR(o.enclosed_volume_um3 / v_outer, 1.0, 0.03);
  EXPECT_NEAR(o.volume_um3 / (v_outer - v_inner), 1.0, 0.05);
  EXPECT_NEAR(o.area_um2 / (4 * std::numbers::pi * 4.0), 1.0, 0.03);  // outer area only
  EXPECT_NEAR(o.centroid_um[2], 3.9, 0.02);

  // The correction shrinks the material where it lines the cavity (concave
  // seen from the material) and grows the outer shell: both get closer.
  MeasureSettings s = iso130();
  s.blur_sigma_um = ph.blur_sigma_um;
  const auto c = measure(ph, s);
  ASSERT_EQ(c.objects.size(), 1u);
  EXPECT_TRUE(c.warnings.empty());
  const double cavity_before = o.enclosed_volume_um3 - o.volume_um3;
  const double cavity_after = c.objects[0].enclosed_volume_um3 - c.objects[0].volume_um3;
  EXPECT_GT(cavity_after, cavity_before);
  EXPECT_LT(std::abs(c.objects[0].enclosed_volume_um3 / v_outer - 1),
            std::abs(o.enclosed_volume_um3 / v_outer - 1));
  EXPECT_LT(std::abs(cavity_after / v_inner - 1), std::abs(cavity_before / v_inner - 1));
}

// Objects nested in a cavity are separate objects; the capsule's outer shell
// is still the one facing the outside.
TEST(StreamingMeasurer, ObjectInsideACavityIsSeparate) {
  Ellipsoid outer = ball(3.9, 3.5, 3.9, 2.2);
  Ellipsoid inner = ball(3.9, 3.5, 3.9, 1.5);
  inner.subtract = true;
  PhantomSpec spec = small_spec();
  spec.psf_sigma_xy_um = spec.psf_sigma_z_um = 0;
  const Phantom ph = render(spec, {outer, inner, ball(3.9, 3.5, 3.9, 0.7)});
  const auto r = measure(ph, iso130());
  ASSERT_EQ(r.objects.size(), 2u);
  const auto& capsule = r.objects[0].volume_um3 > r.objects[1].volume_um3 ? r.objects[0] : r.objects[1];
  const auto& core = &capsule == &r.objects[0] ? r.objects[1] : r.objects[0];
  EXPECT_NEAR(capsule.enclosed_volume_um3 / (4.0 / 3.0 * std::numbers::pi * std::pow(2.2, 3)), 1, 0.03);
  EXPECT_NEAR(core.enclosed_volume_um3 / (4.0 / 3.0 * std::numbers::pi * std::pow(0.7, 3)), 1, 0.08);
}

TEST(StreamingMeasurer, NonUniformZFromTheStageReadBack) {
  PhantomSpec spec = small_spec();
  spec.psf_sigma_xy_um = spec.psf_sigma_z_um = 0;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.08, 0.08);
  for (int k = 0; k < spec.depth; ++k) spec.z_um.push_back(k * 0.2622 + jitter(rng));
  const Phantom ph = render(spec, {ball(3.9, 3.5, 3.9, 2.0)});
  const auto r = measure(ph, iso130());
  ASSERT_EQ(r.objects.size(), 1u);
  const double v = 4.0 / 3.0 * std::numbers::pi * 8.0;
  EXPECT_NEAR(r.objects[0].volume_um3 / v, 1.0, 0.015);
  EXPECT_NEAR(r.objects[0].area_um2 / (4 * std::numbers::pi * 4.0), 1.0, 0.015);
  // Ignoring the read-back (uniform z) measures a worse volume.
  StreamingMeasurer m(ph.grid, iso130());
  for (int k = 0; k < spec.depth; ++k) m.push(k, k * 0.2622, testing::view_of(ph, k));
  EXPECT_GT(std::abs(m.result().objects[0].volume_um3 / v - 1.0),
            std::abs(r.objects[0].volume_um3 / v - 1.0));
}

TEST(StreamingMeasurer, AxialScaleStretchesZ) {
  const Phantom ph = render(small_spec(), {ball(3.9, 3.5, 3.9, 1.5)});
  MeasureSettings s = iso130();
  const auto plain = measure(ph, s);
  s.axial_scale = 1.1;
  const auto scaled = measure(ph, s);
  ASSERT_EQ(scaled.objects.size(), 1u);
  EXPECT_NEAR(scaled.objects[0].volume_um3 / plain.objects[0].volume_um3, 1.1, 1e-9);
  EXPECT_NEAR(scaled.objects[0].centroid_um[2] / plain.objects[0].centroid_um[2], 1.1, 1e-9);
}

TEST(StreamingMeasurer, SixteenBitDataWithAnEightBitIso) {
  PhantomSpec spec = small_spec();
  spec.bits = 16;
  const Phantom ph = render(spec, {ball(3.9, 3.5, 3.9, 1.5)});
  PhantomSpec spec8 = small_spec();
  const Phantom ph8 = render(spec8, {ball(3.9, 3.5, 3.9, 1.5)});
  const auto r16 = measure(ph, iso130());
  const auto r8 = measure(ph8, iso130());
  ASSERT_EQ(r16.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(r16.objects[0].volume_um3, r8.objects[0].volume_um3);  // same values
  EXPECT_TRUE(r16.warnings.empty());
}

TEST(StreamingMeasurer, IsoOutsideTheDataRangeGivesAFlaggedEmptyResult) {
  const Phantom ph = render(small_spec(), {ball(3.9, 3.5, 3.9, 1.5)});
  MeasureSettings s;
  s.iso = 300;
  const auto r = measure(ph, s);
  EXPECT_TRUE(r.objects.empty());
  EXPECT_TRUE(r.final);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("above the data maximum"));
  s.iso = 5;  // below the background: everything is in
  const auto all_in = measure(ph, s);
  ASSERT_EQ(all_in.objects.size(), 1u);
  EXPECT_TRUE(all_in.objects[0].touches_border);
  EXPECT_THAT(all_in.warnings.at(0), HasSubstr("below the data minimum"));
}

TEST(StreamingMeasurer, ConstantDataWithAutoIsoIsFlaggedEmpty) {
  PhantomSpec spec = small_spec();
  const Phantom ph = render(spec, std::vector<Ellipsoid>{});
  const auto r = measure(ph, MeasureSettings{});
  EXPECT_TRUE(r.objects.empty());
  EXPECT_FALSE(r.warnings.empty());
}

TEST(StreamingMeasurer, BadInputGivesClearErrors) {
  const Grid grid{8, 6, 4, 0.2, 0.2};
  std::vector<std::uint8_t> pixels(8 * 6, 0);
  SliceView v{8, 6, 8, pixels.data(), 0};
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  StreamingMeasurer m(grid, iso130());
  SliceView wrong_size{7, 6, 8, pixels.data(), 0};
  EXPECT_THAT(message([&] { m.push(0, 0.0, wrong_size); }), HasSubstr("does not match the grid"));
  SliceView wrong_bits{8, 6, 12, pixels.data(), 0};
  EXPECT_THAT(message([&] { m.push(0, 0.0, wrong_bits); }), HasSubstr("bits must be 8 or 16"));
  EXPECT_THAT(message([&] { m.push(4, 0.0, v); }), HasSubstr("out of range"));
  EXPECT_THAT(message([&] { m.push(-1, 0.0, v); }), HasSubstr("out of range"));
  EXPECT_THAT(message([&] { m.push(0, std::nan(""), v); }), HasSubstr("not finite"));
  m.push(1, 1.0, v);
  EXPECT_THAT(message([&] { m.push(1, 1.0, v); }), HasSubstr("pushed twice"));
  EXPECT_THAT(message([&] { m.push(0, 1.5, v); }), HasSubstr("must increase"));
  EXPECT_THAT(message([&] { m.push(3, 0.5, v); }), HasSubstr("must increase"));
  std::vector<std::uint16_t> wide(8 * 6, 0);
  SliceView sixteen{8, 6, 16, wide.data(), 0};
  EXPECT_THAT(message([&] { m.push(2, 2.0, sixteen); }), HasSubstr("16-bit data in a 8-bit"));
  SliceView null_data{8, 6, 8, nullptr, 0};
  EXPECT_THAT(message([&] { m.push(2, 2.0, null_data); }), HasSubstr("no pixel data"));
  // Nothing above was accepted: the measurer still works.
  m.push(0, 0.0, v);
  m.push(2, 2.0, v);
  m.push(3, 3.0, v);
  EXPECT_TRUE(m.result().objects.empty());

  EXPECT_THAT(message([&] { StreamingMeasurer(Grid{8, 6, 1, 0.2, 0.2}, iso130()); }),
              HasSubstr("depth must be >= 2"));
  EXPECT_THAT(message([&] { StreamingMeasurer(Grid{8, 6, 0, 0.2, 0.2}, iso130()); }),
              HasSubstr("depth must be >= 2"));
  EXPECT_THAT(message([&] { StreamingMeasurer(Grid{8, 6, 4, 0.0, 0.2}, iso130()); }),
              HasSubstr("pixel size"));
  MeasureSettings nan_iso;
  nan_iso.iso = std::nan("");
  EXPECT_THAT(message([&] { StreamingMeasurer(grid, nan_iso); }), HasSubstr("iso must be finite"));
  MeasureSettings bad_scale;
  bad_scale.axial_scale = 0;
  EXPECT_THAT(message([&] { StreamingMeasurer(grid, bad_scale); }), HasSubstr("axial_scale"));
}

// The blur-bias correction moves a blurred ball's volume and area back to
// the physical ones, and reports how much it added.
TEST(StreamingMeasurer, BlurBiasCorrection) {
  PhantomSpec spec = small_spec();
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  const Phantom ph = render(spec, {ball(3.9, 3.5, 3.9, 2.4)});
  MeasureSettings s = iso130();
  const auto plain = measure(ph, s);
  s.blur_sigma_um = ph.blur_sigma_um;
  const auto corrected = measure(ph, s);
  const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(2.4, 3);
  const double a = 4 * std::numbers::pi * 2.4 * 2.4;
  const auto& p = plain.objects.at(0);
  const auto& c = corrected.objects.at(0);
  EXPECT_LT(p.volume_um3 / v, 0.98);  // blur makes it read low
  EXPECT_NEAR(c.volume_um3 / v, 1.0, 0.003);
  EXPECT_NEAR(c.area_um2 / a, 1.0, 0.004);
  EXPECT_NEAR(c.volume_um3 - p.volume_um3, c.volume_correction_um3, 1e-9);
  EXPECT_NEAR(c.area_um2 - p.area_um2, c.area_correction_um2, 1e-9);
  EXPECT_EQ(p.volume_correction_um3, 0.0);
  MeasureSettings bad = iso130();
  bad.blur_sigma_um = std::array<double, 3>{0.1, -0.1, 0.2};
  EXPECT_THROW(StreamingMeasurer(ph.grid, bad), std::invalid_argument);
}

TEST(StreamingMeasurer, RowStrideIsHonoured) {
  const Grid grid{4, 3, 3, 1.0, 1.0};
  // A single bright voxel in the middle slice, stored with padded rows.
  std::vector<std::uint8_t> empty(3 * 8, 0), mid(3 * 8, 0);
  mid[1 * 8 + 2] = 200;
  std::fill(empty.begin(), empty.end(), 0);
  for (int i = 0; i < 3; ++i) mid[i * 8 + 5] = 250;  // beyond the row: must be ignored
  StreamingMeasurer m(grid, iso130());
  m.push(0, 0, SliceView{4, 3, 8, empty.data(), 8});
  m.push(1, 1, SliceView{4, 3, 8, mid.data(), 8});
  m.push(2, 2, SliceView{4, 3, 8, empty.data(), 8});
  const auto r = m.result();
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].voxels, 1u);
  EXPECT_NEAR(r.objects[0].centroid_um[0], 2.0, 1e-12);
  EXPECT_NEAR(r.objects[0].centroid_um[1], 1.0, 1e-12);
}

// The rim's step contrast over the sample slices (every stride-th) as the
// measurer's contract says: restored and smoothed as measured, the blur the
// PSF's plus the smoothing's (taken as Gaussian), the noise half-way between the estimate's
// background and plateau variances, levels within C/8 of the interior's.
double expected_step_contrast(const Phantom& ph, const MeasureSettings& s, const IsoEstimate& e, int stride) {
  std::vector<int> ks;
  for (int k = 0; k < ph.grid.depth; k += stride) ks.push_back(k);
  const int n = int(ks.size());
  const auto& sg = s.gaussian_sigma_um;
  filters::SliceSmoother sm(ph.grid.width, ph.grid.height, n, ph.grid.pixel_x_um, ph.grid.pixel_y_um, sg);
  const double dz = (ph.z_um[std::size_t(ks.back())] - ph.z_um[0]) / (n - 1);
  threshold::StepSettings ss;
  ss.width = ph.grid.width;
  ss.height = ph.grid.height;
  ss.pixel_x_um = ph.grid.pixel_x_um;
  ss.pixel_y_um = ph.grid.pixel_y_um;
  const auto& psf = *s.blur_sigma_um;
  ss.blur_variance_um2 = {psf[0] * psf[0] + sm.variance_x_um2(), psf[1] * psf[1] + sm.variance_y_um2(),
                          psf[2] * psf[2]};
  const std::vector<double> kx = sm.kernel_x(), ky = sm.kernel_y(), kz = threshold::uniform_z_weights(sg[2], dz);
  ss.noise = threshold::step_noise(0.5 * (e.background_variance + e.plateau_variance), {kx, ky, kz},
                                   {ph.grid.pixel_x_um, ph.grid.pixel_y_um, dz});
  const double c0 = e.plateau_mean - e.background_mean;
  ss.provisional_contrast = c0;
  ss.level_lo = e.background_mean + 0.5 * c0 - c0 / 8;
  ss.level_hi = e.background_mean + 0.5 * c0 + c0 / 8;
  threshold::StepAccumulator acc(ss);
  for (int j = 0; j < n; ++j) {
    const SliceView view = testing::view_of(ph, ks[std::size_t(j)]);
    filters::SliceInput in = filters::SliceInput::view(view.bits, view.data);
    in.replaced = restored_clipped(e, view.bits, view.data, ph.grid.width, ph.grid.height);
    for (int f : sm.add(j, ph.z_um[std::size_t(ks[std::size_t(j)])], std::move(in))) {
      std::vector<float> smoothed = sm.take(f);  // before its z variance, which take() computes
      acc.add(ph.z_um[std::size_t(ks[std::size_t(f)])], sm.variance_z_um2(f), std::move(smoothed));
    }
  }
  return acc.contrast(e.background_mean, c0).value_or(0.0);
}

// Dual-pass arrival (even grid indices, then odd) with the auto iso taken from
// pass 1: the level is known once pass 1 ends, pass 2's slabs are measured as
// they arrive, and the bits do not depend on the arrival order. With
// gaussian-3d and the blur known, the level's contrast is the mean of the
// interior's and the rim's step contrast, both from pass 1's slices.
TEST(StreamingMeasurer, AutoIsoFromPassOneStreamsPassTwo) {
  PhantomSpec spec = small_spec();
  spec.photons_at_plateau = 40;
  const Phantom ph = render(spec, {ball(3.9, 3.5, 3.9, 1.6)});
  const int d = ph.grid.depth;
  // blur 1: told a blur of sigma_z 0.8 um, four times the phantom's: the
  // plateau neighbourhood reaches ceil(1.5 sigma_z / sample spacing) =
  // ceil(1.5 x 0.8 / 0.5244) = 3 sample slices, and the steps, read with so
  // wide a blur, ask for a contrast outside the window around the
  // interior's: the interior's alone is used. blur 2: the phantom's own blur,
  // reach 1: the steps are used.
  for (const auto& [filter, blur] : {std::pair{Prefilter::None, 0}, std::pair{Prefilter::Gaussian3D, 0},
                                     std::pair{Prefilter::Gaussian3D, 1}, std::pair{Prefilter::Gaussian3D, 2}}) {
    const bool told_blur = blur > 0;
    MeasureSettings s;
    s.prefilter = filter;
    s.auto_iso_stride = 2;
    if (blur == 1) s.blur_sigma_um = std::array<double, 3>{0.1, 0.1, 0.8};
    if (blur == 2) s.blur_sigma_um = ph.blur_sigma_um;
    std::vector<int> dual;
    for (int k = 0; k < d; k += 2) dual.push_back(k);
    for (int k = 1; k < d; k += 2) dual.push_back(k);
    StreamingMeasurer m(ph.grid, s);
    int last_slabs = -1;
    for (std::size_t i = 0; i < dual.size(); ++i) {
      m.push(dual[i], ph.z_um[dual[i]], testing::view_of(ph, dual[i]));
      const MeasurementResult live = m.snapshot();
      if (i + 1 < (dual.size() + 1) / 2) {
        EXPECT_FALSE(live.iso_resolved) << i;
      }
      if (i + 4 == dual.size()) {
        EXPECT_TRUE(live.iso_resolved);
        EXPECT_GT(live.slabs_measured, d / 2) << "pass 2's slabs are measured as they arrive";
        last_slabs = live.slabs_measured;
      }
    }
    ASSERT_GT(last_slabs, 0);
    const MeasurementResult dual_result = m.result();
    ASSERT_EQ(dual_result.objects.size(), 1u);
    // The level is the estimate over pass 1's slices.
    std::vector<SliceView> pass1;
    for (int k = 0; k < d; k += 2) pass1.push_back(testing::view_of(ph, k));
    const IsoEstimate e = estimate_iso(pass1, blur == 1 ? 3 : 1);
    if (blur == 1) {
      EXPECT_NE(e.plateau_mean, estimate_iso(pass1).plateau_mean);
    }
    if (filter != Prefilter::Gaussian3D) {
      EXPECT_EQ(dual_result.iso, e.iso);
      EXPECT_EQ(dual_result.contrast_interior, 0.0);
      EXPECT_EQ(dual_result.contrast_steps, 0.0);
    } else if (blur != 2) {
      // Without the blur there are no steps to read, and with the wrong one
      // they leave the window: the interior's level.
      EXPECT_EQ(dual_result.iso, e.background_mean + 0.5 * (e.plateau_mean - e.background_mean));
      EXPECT_EQ(dual_result.contrast_interior, e.plateau_mean - e.background_mean);
      EXPECT_EQ(dual_result.contrast_steps, 0.0);
      if (told_blur) {
        EXPECT_EQ(expected_step_contrast(ph, s, e, 2), 0.0);
      }
    } else {
      const double interior = e.plateau_mean - e.background_mean;
      const double steps = expected_step_contrast(ph, s, e, 2);
      EXPECT_EQ(dual_result.contrast_interior, interior);
      EXPECT_EQ(dual_result.contrast_steps, steps);
      // A 1.6 um ball read on pass 1's 0.52 um sample spacing, 40 photons:
      // the two agree to 10 % (6 % here), well inside the window of C / 4.
      EXPECT_NEAR(steps / interior, 1, 0.1);
      EXPECT_EQ(dual_result.iso, e.background_mean + 0.5 * (0.5 * (interior + steps)));
    }
    std::vector<int> order = testing::in_order(d);
    std::mt19937 rng(5);
    std::shuffle(order.begin(), order.end(), rng);
    expect_bit_identical(measure(ph, s, order), dual_result);
    expect_bit_identical(measure(ph, s), dual_result);
  }
}

TEST(StreamingMeasurer, AutoIsoStrideMustLeaveTwoSlices) {
  const Phantom ph = render(small_spec(), {ball(3.9, 3.5, 3.9, 1.5)});
  MeasureSettings s;
  s.auto_iso_stride = 0;
  EXPECT_THROW(StreamingMeasurer(ph.grid, s), std::invalid_argument);
  s.auto_iso_stride = ph.grid.depth;
  EXPECT_THROW(StreamingMeasurer(ph.grid, s), std::invalid_argument);
  s.iso = 130;  // a numeric iso never estimates
  EXPECT_NO_THROW(StreamingMeasurer(ph.grid, s));
}

}  // namespace
}  // namespace pinhole::processing
