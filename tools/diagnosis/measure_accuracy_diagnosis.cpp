// Diagnosis of the photon-limited ellipsoid row of the accuracy sweep (not a
// test; built with it, run by hand). For each of the row's 64 cases, the
// volume / area errors (%) of:
//   auto8   the recommended pipeline on the 8-bit phantom (the sweep's numbers);
//   auto16  the same on the same noise rendered in 16 bits (nothing clips);
//   oracle  16 bits, iso = (background mean + the mean of the voxels whose
//           blurred coverage is >= 0.999, known from the phantom) / 2: the
//           best a plateau taken from the object's interior can do;
//   at130   16 bits at the true half-maximum 130 (surface noise only);
//   clean   noise-free at 130 (the blur correction's residual);
// then the worst and mean of each over the row, and the fit of the noise's
// area excess (at130 - clean) against 1 / photons.
//
//   build/tools/diagnosis/processing_measure_accuracy_diagnosis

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

struct Errors {
  double dv = NAN, da = NAN;
};

// The recommended pipeline (gaussian-3d, the phantom's blur), iso given or auto.
Errors measure_errors(const Phantom& ph, const Ellipsoid& e, std::optional<double> iso) {
  MeasureSettings s;
  s.iso = iso;
  s.blur_sigma_um = ph.blur_sigma_um;
  s.prefilter = Prefilter::Gaussian3D;
  const MeasurementResult r = measure(ph, s);
  if (r.objects.size() != 1) return {};
  return {100 * (r.objects[0].volume_um3 / ellipsoid_volume(e.semi_axes_um) - 1),
          100 * (r.objects[0].area_um2 / ellipsoid_area(e.semi_axes_um) - 1)};
}

struct Summary {
  const char* name;
  double worst_v = 0, worst_a = 0, sum_v = 0, sum_a = 0;
  int n = 0;
  void add(const Errors& x) {
    worst_v = std::max(worst_v, std::abs(x.dv));
    worst_a = std::max(worst_a, std::abs(x.da));
    sum_v += x.dv;
    sum_a += x.da;
    ++n;
  }
};

}  // namespace

int main() {
  const SweepRowShape row{0.2622, 2.5, false, 16, 30};
  std::mt19937_64 rng(1998);
  std::uniform_real_distribution<double> u(0, 1);
  Summary sums[5] = {{"auto8"}, {"auto16"}, {"oracle"}, {"at130"}, {"clean"}};
  double sxx = 0, sxy = 0;  // area excess against 1 / photons, through the origin
  std::printf("case semi-axes photons | auto8 dV dA | auto16 | oracle iso dV dA | at130 | clean\n");
  for (int centre = 0; centre < 8; ++centre) {
    for (int orientation = 0; orientation < 8; ++orientation) {
      const SweepCase c = sweep_case(row, centre, orientation, rng, u);
      const Ellipsoid& e = c.ellipsoid;
      const Phantom ph8 = render(c.spec, {e});
      PhantomSpec s16 = c.spec;
      s16.bits = 16;
      const Phantom ph16 = render(s16, {e});
      PhantomSpec s0 = c.spec;
      s0.photons_at_plateau = 0;
      const Phantom ph0 = render(s0, {e});

      std::vector<SliceView> v16;
      for (int k = 0; k < ph16.grid.depth; ++k) v16.push_back(view_of(ph16, k));
      const IsoEstimate est16 = estimate_iso(v16, 2);
      double deep_sum = 0;
      long deep_n = 0;
      const std::size_t plane = std::size_t(ph16.grid.width) * ph16.grid.height;
      for (int k = 0; k < ph16.grid.depth; ++k) {
        for (std::size_t p = 0; p < plane; ++p) {
          if (ph16.coverage[k * plane + p] >= 0.999) {
            deep_sum += ph16.slices16[k][p];
            ++deep_n;
          }
        }
      }
      const double oracle_iso = 0.5 * (est16.background_mean + deep_sum / double(deep_n));

      const Errors x[5] = {measure_errors(ph8, e, std::nullopt),
                           measure_errors(ph16, e, std::nullopt),
                           measure_errors(ph16, e, oracle_iso),
                           measure_errors(ph16, e, 130.0),
                           measure_errors(ph0, e, 130.0)};
      for (int i = 0; i < 5; ++i) sums[i].add(x[i]);
      const double inv_p = 1 / c.spec.photons_at_plateau;
      sxx += inv_p * inv_p;
      sxy += inv_p * (x[3].da - x[4].da);
      std::printf("%d.%d %.2f %.2f %.2f %.1f | %+.3f %+.3f | %+.3f %+.3f | %.2f %+.3f %+.3f | "
                  "%+.3f %+.3f | %+.3f %+.3f\n",
                  centre, orientation, e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2],
                  c.spec.photons_at_plateau, x[0].dv, x[0].da, x[1].dv, x[1].da, oracle_iso,
                  x[2].dv, x[2].da, x[3].dv, x[3].da, x[4].dv, x[4].da);
      std::fflush(stdout);
    }
  }
  for (const Summary& s : sums) {
    std::printf("%-7s worst volume %.3f mean %+.3f | worst area %.3f mean %+.3f (%d cases)\n",
                s.name, s.worst_v, s.sum_v / s.n, s.worst_a, s.sum_a / s.n, s.n);
  }
  std::printf("noise area excess (at130 - clean) = %.2f %% / photons\n", sxy / sxx);
}
