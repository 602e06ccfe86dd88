// Diagnosis of the photon-limited fields row of the accuracy sweep (not a
// test; built with it, run by hand): does its miss come from the one auto
// level a field shares? For each of the row's 64 objects (16 fields of 4,
// the sweep's draws), volume / area errors (%) of:
//   field   the field measured once, as the sweep does (one level for all four);
//   alone   the object's cell cropped from the same field (the same noise,
//           blur and photons) and measured alone: its own auto level;
//   @field  the crop at the field's level, given as a number (checks that the
//           crop changes nothing but the level: volume as in the field);
//   @130    the crop at the true half-maximum 130 (the rim's noise only);
// with both levels and the crop's two contrasts (interior, steps). Then the
// worst / mean / sd of each column, the spread within the fields, and how
// well the level difference predicts the error difference.
//
//   build/tests/unit/processing/accuracy/processing_measure_fields_diagnosis

#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "support/error_summary.hpp"
#include "support/measure_phantom.hpp"
#include "support/sweep_field.hpp"

using namespace pinhole::processing;
using namespace pinhole::processing::testing;

namespace {

// Cell (x0, y0, w, h) of a field, every slice, as a stack of its own.
Phantom crop(const Phantom& field, int x0, int y0, int w, int h) {
  Phantom c;
  c.grid = field.grid;
  c.grid.width = w;
  c.grid.height = h;
  c.z_um = field.z_um;
  c.blur_sigma_um = field.blur_sigma_um;
  for (const auto& s : field.slices8) {
    std::vector<std::uint8_t> out(std::size_t(w) * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        out[std::size_t(y) * w + x] = s[std::size_t(y0 + y) * field.grid.width + x0 + x];
      }
    }
    c.slices8.push_back(std::move(out));
  }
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

}  // namespace

int main() {
  const SweepRowShape row{0.2622, 2.5, false, 16, 30};
  const int per_field = 4;
  std::mt19937_64 rng(1999);
  std::uniform_real_distribution<double> u(0, 1);
  ErrorSummary v_field{"field"}, v_alone{"alone"}, v_at_field{"@field"}, v_at130{"@130"};
  ErrorSummary a_field{"field"}, a_alone{"alone"};
  ErrorSummary from_field_mean{"field - its field's mean"}, alone_from_field_mean{"alone - the field's alone mean"};
  // Regression of (alone - field) volume error on (alone - field) level.
  double sxx = 0, sxy = 0, syy = 0;
  int n = 0;
  std::printf("field obj semi-axes photons | iso field alone | C interior steps (alone) | "
              "field dV dA | alone dV dA | @field dV | @130 dV\n");
  for (int fi = 0; fi < 64 / per_field; ++fi) {
    const SweepField f = sweep_field(row, fi, per_field, rng, u);
    const Phantom ph = render(f.spec, f.truth);
    const MeasurementResult rf = measure(ph, recommended(ph, std::nullopt));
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
      const Errors at_field = alone_errors(cell, e, shift, rf.iso);
      const Errors at130 = alone_errors(cell, e, shift, 130.0);
      v_field.add(ef[i].dv), a_field.add(ef[i].da);
      v_alone.add(ea[i].dv), a_alone.add(ea[i].da);
      v_at_field.add(at_field.dv), v_at130.add(at130.dv);
      const double dx = ra.iso - rf.iso, dy = ea[i].dv - ef[i].dv;
      sxx += dx * dx, sxy += dx * dy, syy += dy * dy, ++n;
      std::printf("%2d %d %.2f %.2f %.2f %.1f | %.2f %.2f | %.2f %.2f | %+.3f %+.3f | %+.3f %+.3f | %+.3f | %+.3f\n",
                  fi, i, e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2], f.spec.photons_at_plateau,
                  rf.iso, ra.iso, ra.contrast_interior, ra.contrast_steps, ef[i].dv, ef[i].da, ea[i].dv, ea[i].da,
                  at_field.dv, at130.dv);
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
  for (const ErrorSummary* s : {&v_field, &v_alone, &v_at_field, &v_at130, &from_field_mean, &alone_from_field_mean}) {
    std::printf("  %-32s %.3f %+.3f %.3f\n", s->name, s->worst, s->mean(), s->sd());
  }
  std::printf("area error %%, worst / mean / sd:\n");
  for (const ErrorSummary* s : {&a_field, &a_alone}) {
    std::printf("  %-32s %.3f %+.3f %.3f\n", s->name, s->worst, s->mean(), s->sd());
  }
  const double slope = sxy / sxx, r = sxy / std::sqrt(sxx * syy);
  std::printf("alone - field: volume error = %.4f %% per grey level of (alone - field) level, r = %.2f, "
              "level difference sd %.3f grey levels\n", slope, r, std::sqrt(sxx / n));
}
