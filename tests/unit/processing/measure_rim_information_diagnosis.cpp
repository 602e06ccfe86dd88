// How much could the blurred rim tell about the contrast? (Not a test; run by
// hand, about 20 s.) On the 64 cases of the sweep's photon-limited ellipsoid
// row, the noise rendered in 16 bits (nothing clips), the recommended pipeline
// (gaussian-3d, the phantom's blur) at an iso background + C / 2 from:
//   interior  C = the auto iso's plateau mean - background mean (as auto16 of
//             measure_accuracy_diagnosis);
//   shape     C = sum (I - B) / sum f over the blurred coverage f >= 1e-4 of
//             the phantom: the maximum-likelihood contrast (shot noise) when
//             the object's shape is known. sum f = V_true / voxel, so this is
//             flux / true volume: a ceiling, not an estimator;
//   selfcons  C = flux / V(B + C / 2), the flux over the same region (it only
//             has to hold the blur halo), V the measured (blur-corrected)
//             volume, 4 fixed-point iterations from the interior's C;
//   blend     C = the mean of interior and selfcons;
// and the volume error's noise share at other levels B + a C (the interior's
// C), as measured minus noise-free at the true 10 + 240 a: how much a level
// below half-maximum would cut the contrast's leverage (a != 1/2 would need a
// level-aware blur correction; the noise-free residual is not part of it).
//
//   build/tests/unit/processing/accuracy/processing_measure_rim_information_diagnosis

#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "pinhole/processing/estimate_iso.hpp"
#include "support/measure_phantom.hpp"
#include "support/sweep_case.hpp"

using namespace pinhole::processing;
using namespace pinhole::processing::testing;

namespace {

// The recommended pipeline's volume error (%) at a given iso.
double volume_error(const Phantom& ph, const Ellipsoid& e, double iso, double* volume = nullptr) {
  MeasureSettings s;
  s.iso = iso;
  s.blur_sigma_um = ph.blur_sigma_um;
  s.prefilter = Prefilter::Gaussian3D;
  const MeasurementResult r = measure(ph, s);
  if (r.objects.size() != 1) return NAN;
  if (volume) *volume = r.objects[0].volume_um3;
  return 100 * (r.objects[0].volume_um3 / ellipsoid_volume(e.semi_axes_um) - 1);
}

struct Summary {
  const char* name;
  double worst = 0, sum = 0, sum2 = 0;
  int n = 0;
  void add(double x) {
    worst = std::max(worst, std::abs(x));
    sum += x;
    sum2 += x * x;
    ++n;
  }
  void print() const {
    const double mean = sum / n;
    std::printf("%-9s worst volume %.3f mean %+.3f sd %.3f (%d cases)\n", name, worst, mean,
                std::sqrt(std::max(0.0, sum2 / n - mean * mean)), n);
  }
};

}  // namespace

int main() {
  const SweepRowShape row{0.2622, 2.5, false, 16, 30};
  std::mt19937_64 rng(1998);
  std::uniform_real_distribution<double> u(0, 1);
  Summary fits[4] = {{"interior"}, {"shape"}, {"selfcons"}, {"blend"}};
  const double levels[4] = {0.2, 0.3, 0.4, 0.5};
  Summary shares[4] = {{"a=0.2"}, {"a=0.3"}, {"a=0.4"}, {"a=0.5"}};
  std::printf("case | interior shape selfcons blend dV | noise share at a = 0.2 0.3 0.4 0.5\n");
  for (int centre = 0; centre < 8; ++centre) {
    for (int orientation = 0; orientation < 8; ++orientation) {
      const SweepCase c = sweep_case(row, centre, orientation, rng, u);
      const Ellipsoid& e = c.ellipsoid;
      PhantomSpec s16 = c.spec;
      s16.bits = 16;
      const Phantom ph = render(s16, {e});
      PhantomSpec s0 = s16;
      s0.photons_at_plateau = 0;
      const Phantom clean = render(s0, {e});

      std::vector<SliceView> views;
      for (int k = 0; k < ph.grid.depth; ++k) views.push_back(view_of(ph, k));
      const IsoEstimate est = estimate_iso(views, 2);
      const double b = est.background_mean, c_interior = est.plateau_mean - b;

      // Flux and coverage sum over the blur halo (coverage >= 1e-4).
      const std::size_t plane = std::size_t(ph.grid.width) * ph.grid.height;
      const double voxel = ph.grid.pixel_x_um * ph.grid.pixel_y_um * row.step_z_um;
      double flux = 0, coverage = 0;
      for (int k = 0; k < ph.grid.depth; ++k) {
        for (std::size_t p = 0; p < plane; ++p) {
          const double f = ph.coverage[k * plane + p];
          if (f < 1e-4) continue;
          flux += (ph.slices16[k][p] - b) * voxel;
          coverage += f * voxel;
        }
      }
      const double c_shape = flux / coverage;
      double c_self = c_interior, dv_self = NAN;
      for (int it = 0; it < 4; ++it) {
        double v = 0;
        dv_self = volume_error(ph, e, b + 0.5 * c_self, &v);
        c_self = flux / v;
      }
      const double dv[4] = {volume_error(ph, e, b + 0.5 * c_interior),
                            volume_error(ph, e, b + 0.5 * c_shape), dv_self,
                            volume_error(ph, e, b + 0.25 * (c_interior + c_self))};
      for (int i = 0; i < 4; ++i) fits[i].add(dv[i]);
      std::printf("%d.%d | %+.3f %+.3f %+.3f %+.3f |", centre, orientation, dv[0], dv[1], dv[2], dv[3]);
      for (int j = 0; j < 4; ++j) {
        const double share = volume_error(ph, e, b + levels[j] * c_interior) -
                             volume_error(clean, e, 10 + levels[j] * 240);
        shares[j].add(share);
        std::printf(" %+.3f", share);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  for (const Summary& s : fits) s.print();
  std::printf("noise share of the volume error at level B + a C:\n");
  for (const Summary& s : shares) s.print();
}
