// Diagnosis of the photon-limited fields row of the accuracy sweep (not a
// test; built with it, run by hand): does its miss come from the one auto
// level a field shares? For each of the row's 64 objects (16 fields of 4,
// the sweep's draws), volume / area errors (%) of:
//   field   the field measured once, as the sweep does (one auto level for the
//           field, and each object moved to its own by the measurer's
//           per-object level, ObjectMeasurement::iso);
//   alone   the object's cell cropped from the same field (the same noise,
//           blur and photons) and measured alone: its own auto level;
// with both levels and the crop's two contrasts (interior, steps). Then the
// worst / mean / sd of each column, the spread within the fields, how well
// the level difference predicts the error difference, and the volume error
// of each cell at other levels built from the field's and the object's own
// contrasts (the cell of the field with its clipped voxels restored as the
// measurer restores them, at a numeric iso), with a first-order correction
// (the volume's slope in the level) checked against the measured one.
//
//   build/tools/diagnosis/processing_measure_fields_diagnosis

#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "pinhole/processing/estimate_iso.hpp"
#include "support/error_summary.hpp"
#include "support/measure_phantom.hpp"
#include "support/sweep_field.hpp"

using namespace pinhole::processing;
using namespace pinhole::processing::testing;

namespace {

template <typename T>
std::vector<std::vector<T>> crop_slices(const std::vector<std::vector<T>>& slices, int field_w, int x0, int y0,
                                        int w, int h) {
  std::vector<std::vector<T>> out;
  for (const auto& s : slices) {
    std::vector<T> c(std::size_t(w) * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) c[std::size_t(y) * w + x] = s[std::size_t(y0 + y) * field_w + x0 + x];
    }
    out.push_back(std::move(c));
  }
  return out;
}

// Cell (x0, y0, w, h) of a field, every slice, as a stack of its own.
Phantom crop(const Phantom& field, int x0, int y0, int w, int h) {
  Phantom c;
  c.grid = field.grid;
  c.grid.width = w;
  c.grid.height = h;
  c.z_um = field.z_um;
  c.blur_sigma_um = field.blur_sigma_um;
  c.slices8 = crop_slices(field.slices8, field.grid.width, x0, y0, w, h);
  c.slices16 = crop_slices(field.slices16, field.grid.width, x0, y0, w, h);
  return c;
}

MeasureSettings recommended(const Phantom& ph, std::optional<double> iso) {
  MeasureSettings s;
  s.iso = iso;
  s.blur_sigma_um = ph.blur_sigma_um;
  s.prefilter = Prefilter::Gaussian3D;
  return s;
}

struct Errors {
  double dv = NAN, da = NAN;
};

Errors errors_of(const ObjectMeasurement& o, const Ellipsoid& e) {
  return {100 * (o.volume_um3 / ellipsoid_volume(e.semi_axes_um) - 1),
          100 * (o.area_um2 / ellipsoid_area(e.semi_axes_um) - 1)};
}

// The object of r whose centroid is nearest e's centre (nullptr if none).
const ObjectMeasurement* nearest(const MeasurementResult& r, const Ellipsoid& e, const double shift[2]) {
  const ObjectMeasurement* best = nullptr;
  double best_d2 = 1e300;
  for (const ObjectMeasurement& o : r.objects) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(o.centroid_um[std::size_t(k)] + (k < 2 ? shift[k] : 0) - e.center_um[std::size_t(k)], 2);
    if (d2 < best_d2) best_d2 = d2, best = &o;
  }
  return best_d2 < 0.01 ? best : nullptr;
}

Errors alone_errors(const Phantom& cell, const Ellipsoid& e, const double shift[2], std::optional<double> iso,
                    MeasurementResult* out = nullptr) {
  MeasurementResult r = measure(cell, recommended(cell, iso));
  const ObjectMeasurement* o = nearest(r, e, shift);
  if (out) *out = r;
  return o ? errors_of(*o, e) : Errors{};
}

// The background mean the auto level was built on: iso = B + C / 2, C the
// mean of the two contrasts (the interior's alone when the steps are not used).
double background_of(const MeasurementResult& r) {
  const double c = r.contrast_steps > 0 ? 0.5 * (r.contrast_interior + r.contrast_steps) : r.contrast_interior;
  return r.iso - 0.5 * c;
}

// The field as the measurer smooths it: clipped voxels restored from the
// field's own estimate (restore_clipped), times 16 and rounded into 16 bits,
// so that a numeric iso (times 16) sees what the auto one sees, to 1/32 of a
// grey level. (A numeric iso on the 8-bit field skips the restoration.)
Phantom restored_x16(const Phantom& ph, int reach_z) {
  std::vector<SliceView> views;
  for (int k = 0; k < ph.grid.depth; ++k) views.push_back(view_of(ph, k));
  const IsoEstimate est = estimate_iso(views, reach_z);
  Phantom out;
  out.grid = ph.grid;
  out.z_um = ph.z_um;
  out.blur_sigma_um = ph.blur_sigma_um;
  std::vector<float> f(std::size_t(ph.grid.width) * ph.grid.height);
  for (int k = 0; k < ph.grid.depth; ++k) {
    restore_clipped(est, 8, ph.slices8[std::size_t(k)].data(), ph.grid.width, ph.grid.height, f.data());
    std::vector<std::uint16_t> s(f.size());
    for (std::size_t p = 0; p < f.size(); ++p) s[p] = std::uint16_t(std::lround(16 * double(f[p])));
    out.slices16.push_back(std::move(s));
  }
  return out;
}

struct Candidate {
  ErrorSummary v;
  double level = 0;
};

}  // namespace

int main() {
  const SweepRowShape row{0.2622, 2.5, false, 16, 30};
  const int per_field = 4;
  std::mt19937_64 rng(1999);
  std::uniform_real_distribution<double> u(0, 1);
  ErrorSummary v_field{"field"}, v_alone{"alone"};
  ErrorSummary a_field{"field"}, a_alone{"alone"};
  ErrorSummary from_field_mean{"field - its field's mean"}, alone_from_field_mean{"alone - the field's alone mean"};
  // Regression of (alone - at the field's one level) volume error on the
  // level difference.
  double sxx = 0, sxy = 0, syy = 0;
  int n = 0;
  // Other levels for each object: its cell of the restored field (above) at
  // that level, as a number (volume only: a numeric iso has no roughness term).
  Candidate cand[7] = {{{"the field's one level (MeasurementResult::iso)"}},
                       {{"the measurer's own level for it (check: ~ field)"}},
                       {{"own level (~ the alone column; restored as the field)"}},
                       {{"B_f + (interior_f + steps_own) / 2"}},
                       {{"B_f + (interior_own + steps_f) / 2"}},
                       {{"B_f + steps_own / 2"}},
                       {{"true level 130 (the rim's noise only)"}}};
  ErrorSummary check_field{"at the measurer's own level - field"};
  // A first-order correction instead of a second measurement: the field-level
  // volume moved by its slope (central difference, +-0.25 grey levels on the
  // restored cell) to the level B_f + (interior_f + steps_own) / 2.
  ErrorSummary first_order{"first order to B_f + (interior_f + steps_own) / 2"};
  ErrorSummary linearity{"  its difference from the measured one"};
  std::printf("field obj semi-axes photons | iso field own-in-field alone | C interior steps (alone) | "
              "field dV dA | alone dV dA\n");
  for (int fi = 0; fi < 64 / per_field; ++fi) {
    const SweepField f = sweep_field(row, fi, per_field, rng, u);
    const Phantom ph = render(f.spec, f.truth);
    const MeasurementResult rf = measure(ph, recommended(ph, std::nullopt));
    const Phantom ph16 = restored_x16(ph, 2);  // the measurer's reach: ceil(1.5 sigma_z / dz) = 2
    const double bf = background_of(rf);
    const double no_shift[2] = {0, 0};
    Errors ef[4], ea[4];
    for (int i = 0; i < per_field; ++i) {
      const Ellipsoid& e = f.truth[std::size_t(i)];
      const ObjectMeasurement* o = nearest(rf, e, no_shift);
      ef[i] = o ? errors_of(*o, e) : Errors{};
      const int x0 = (i % 2) * f.cell_w, y0 = (i / 2) * f.cell_h;
      const Phantom cell = crop(ph, x0, y0, f.cell_w, f.cell_h);
      const double shift[2] = {x0 * ph.grid.pixel_x_um, y0 * ph.grid.pixel_y_um};
      MeasurementResult ra;
      ea[i] = alone_errors(cell, e, shift, std::nullopt, &ra);
      const Phantom cell16 = crop(ph16, x0, y0, f.cell_w, f.cell_h);
      const double levels[7] = {rf.iso,
                                o ? o->iso : NAN,
                                ra.iso,
                                bf + 0.5 * (rf.contrast_interior + ra.contrast_steps) / 2,
                                bf + 0.5 * (ra.contrast_interior + rf.contrast_steps) / 2,
                                bf + 0.5 * ra.contrast_steps,
                                130.0};
      double at[7];
      for (int c = 0; c < 7; ++c) cand[c].v.add(at[c] = alone_errors(cell16, e, shift, 16 * levels[c]).dv);
      check_field.add(at[1] - ef[i].dv);
      const double slope = 2 * (alone_errors(cell16, e, shift, 16 * (rf.iso + 0.25)).dv -
                                alone_errors(cell16, e, shift, 16 * (rf.iso - 0.25)).dv);
      const double predicted = at[0] + slope * (levels[3] - rf.iso);
      first_order.add(predicted);
      linearity.add(predicted - at[3]);
      v_field.add(ef[i].dv), a_field.add(ef[i].da);
      v_alone.add(ea[i].dv), a_alone.add(ea[i].da);
      // Against the field's one level (at[0]: the field's volume without the
      // per-object level).
      const double dx = ra.iso - rf.iso, dy = ea[i].dv - at[0];
      sxx += dx * dx, sxy += dx * dy, syy += dy * dy, ++n;
      std::printf("%2d %d %.2f %.2f %.2f %.1f | %.2f %.2f %.2f | %.2f %.2f | %+.3f %+.3f | %+.3f %+.3f\n",
                  fi, i, e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2], f.spec.photons_at_plateau,
                  rf.iso, levels[1], ra.iso, ra.contrast_interior, ra.contrast_steps, ef[i].dv, ef[i].da, ea[i].dv, ea[i].da);
      std::fflush(stdout);
    }
    double mf = 0, ma = 0;
    for (int i = 0; i < per_field; ++i) mf += ef[i].dv / per_field, ma += ea[i].dv / per_field;
    for (int i = 0; i < per_field; ++i) {
      from_field_mean.add(ef[i].dv - mf);
      alone_from_field_mean.add(ea[i].dv - ma);
    }
  }
  std::printf("\nvolume error %%, worst / mean / sd over %d objects:\n", v_field.n);
  for (const ErrorSummary* s : {&v_field, &v_alone, &from_field_mean, &alone_from_field_mean}) {
    std::printf("  %-32s %.3f %+.3f %.3f\n", s->name, s->worst, s->mean(), s->sd());
  }
  std::printf("area error %%, worst / mean / sd:\n");
  for (const ErrorSummary* s : {&a_field, &a_alone}) {
    std::printf("  %-32s %.3f %+.3f %.3f\n", s->name, s->worst, s->mean(), s->sd());
  }
  std::printf("\nvolume error %%, worst / mean / sd, its cell of the restored field at each level:\n");
  for (const Candidate& c : cand) std::printf("  %-42s %.3f %+.3f %.3f\n", c.v.name, c.v.worst, c.v.mean(), c.v.sd());
  for (const ErrorSummary* x : {&check_field, &first_order, &linearity}) {
    std::printf("  %-42s %.3f %+.3f %.3f\n", x->name, x->worst, x->mean(), x->sd());
  }
  const double slope = sxy / sxx, r = sxy / std::sqrt(sxx * syy);
  std::printf("alone - at the field's level: volume error = %.4f %% per grey level of (alone - field) level, r = %.2f, "
              "level difference sd %.3f grey levels\n", slope, r, std::sqrt(sxx / n));
}
