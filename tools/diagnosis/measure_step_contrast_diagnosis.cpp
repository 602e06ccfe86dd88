// Each correction of the step contrast on its own (not a test; run by hand,
// docs/measurement.md, "The step contrast"). The library's own pieces
// (SliceSmoother at the default 0.25 um, StepAccumulator), 16-bit phantoms so
// that nothing clips:
//   curvature: the 64 noise-free ellipsoids of the photon-limited row
//     (2-3 um, <= 2.5:1): C / 240 - 1 with the planar model, the ball's
//     formula, the general reduction as a scale of g and as a wider profile;
//   noise: noisy beads (15 um: curvature ~0.1 %) and the noisy ellipsoids:
//     C(noisy) / C(noise-free, same shape and model) - 1 without and with the
//     noise term, against the noise term's own prediction;
//   ellipsoids, noisy, everything on: C / 240 - 1.
//
//   build/tools/diagnosis/processing_measure_step_contrast_diagnosis [cases]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "filters/slice_smoother.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "support/error_summary.hpp"
#include "support/measure_phantom.hpp"
#include "support/sweep_case.hpp"
#include "threshold/step_contrast.hpp"

using namespace pinhole::processing;
using namespace pinhole::processing::testing;
using threshold::StepSettings;

namespace {

struct Summary : ErrorSummary {
  void print() const { std::printf("%-34s mean %+.3f %% sd %.3f %% worst %.3f %% (%d)\n", name, mean(), sd(), worst, n); }
};

// C from the steps of ph (16 bits) smoothed at 0.25 um.
double step_c(const Phantom& ph, StepSettings::Curvature mode, double noise_variance, double b, double c0,
              bool normal_noise = true) {
  const std::array<double, 3> sg{0.25, 0.25, 0.25};
  const int w = ph.grid.width, h = ph.grid.height, d = ph.grid.depth;
  filters::SliceSmoother sm(w, h, d, ph.grid.pixel_x_um, ph.grid.pixel_y_um, sg);
  StepSettings s;
  s.width = w;
  s.height = h;
  s.pixel_x_um = ph.grid.pixel_x_um;
  s.pixel_y_um = ph.grid.pixel_y_um;
  const auto& psf = ph.blur_sigma_um;
  s.blur_variance_um2 = {psf[0] * psf[0] + sm.variance_x_um2(), psf[1] * psf[1] + sm.variance_y_um2(),
                         psf[2] * psf[2]};
  const double dz = (ph.z_um.back() - ph.z_um.front()) / (d - 1);
  if (std::getenv("PINHOLE_STEP_KURTOSIS")) {  // the smoother's kurtosis (not used by the measurer)
    s.fourth_cumulant_um4 = {threshold::fourth_cumulant(sm.kernel_x(), ph.grid.pixel_x_um),
                             threshold::fourth_cumulant(sm.kernel_y(), ph.grid.pixel_y_um),
                             threshold::fourth_cumulant(threshold::uniform_z_weights(sg[2], dz), dz)};
  }
  if (noise_variance > 0) {
    s.noise = threshold::step_noise(noise_variance,
                                    {sm.kernel_x(), sm.kernel_y(), threshold::uniform_z_weights(sg[2], dz)},
                                    {ph.grid.pixel_x_um, ph.grid.pixel_y_um, dz});
    s.provisional_contrast = c0;
    s.normal_noise = normal_noise;
  }
  s.level_lo = b + 0.5 * c0 - c0 / 8;
  s.level_hi = b + 0.5 * c0 + c0 / 8;
  s.curvature = mode;
  threshold::StepAccumulator acc(s);
  for (int k = 0; k < d; ++k) {
    std::vector<float> v(std::size_t(w) * h);
    for (std::size_t p = 0; p < v.size(); ++p) v[p] = float(ph.slices16[std::size_t(k)][p]);
    for (int f : sm.add(k, ph.z_um[std::size_t(k)], std::move(v))) {
      std::vector<float> smoothed = sm.take(f);  // before its z variance, which take() computes
      auto out = acc.add(ph.z_um[std::size_t(f)], sm.variance_z_um2(f), std::move(smoothed));
      sm.recycle(out);
    }
  }
  return acc.contrast(b, c0).value_or(NAN);
}

}  // namespace

// One sweep case in 16 bits, noisy and noise-free: the noise-free step
// contrast (general curvature, as a wider profile), the noisy one without the
// noise terms, with both and with the steps' term only, and the interior's.
struct CaseContrasts {
  Phantom noisy, clean;
  double clean_width = 0, noisy_none = 0, noisy_both = 0, noisy_steps_only = 0, interior = 0;
};
CaseContrasts case_contrasts(const SweepCase& c) {
  using M = StepSettings::Curvature;
  PhantomSpec s16 = c.spec;
  s16.bits = 16;
  PhantomSpec s0 = s16;
  s0.photons_at_plateau = 0;
  CaseContrasts out{render(s16, {c.ellipsoid}), render(s0, {c.ellipsoid})};
  out.clean_width = step_c(out.clean, M::Width, 0, 10, 240);
  std::vector<SliceView> views;
  for (int k = 0; k < out.noisy.grid.depth; ++k) views.push_back(view_of(out.noisy, k));
  const IsoEstimate est = estimate_iso(views, 2);
  const double b = est.background_mean;
  out.interior = est.plateau_mean - b;
  const double nv = 0.5 * (est.background_variance + est.plateau_variance);
  out.noisy_none = step_c(out.noisy, M::Width, 0, b, out.interior);
  out.noisy_both = step_c(out.noisy, M::Width, nv, b, out.interior);
  out.noisy_steps_only = step_c(out.noisy, M::Width, nv, b, out.interior, false);
  return out;
}

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 64;
  using M = StepSettings::Curvature;
  {
    const SweepRowShape row{0.2622, 2.5, false, 16, 30};
    std::mt19937_64 rng(1998);
    std::uniform_real_distribution<double> u(0, 1);
    Summary planar{"clean ellipsoids, planar"}, ball{"clean ellipsoids, ball formula"},
        scale{"clean ellipsoids, general, scale"}, width{"clean ellipsoids, general, width"};
    Summary raw{"noisy ellipsoids, share, no term"}, term{"noisy ellipsoids, share, both terms"},
        pred{"noisy ellipsoids, share, steps' term only"}, all{"noisy ellipsoids, C/240-1"},
        interior{"noisy ellipsoids, interior C/240-1"}, mean{"noisy ellipsoids, mean C/240-1"};
    int done = 0;
    for (int centre = 0; centre < 8; ++centre) {
      for (int orientation = 0; orientation < 8; ++orientation) {
        const SweepCase c = sweep_case(row, centre, orientation, rng, u);
        if (done++ >= cases) continue;
        const CaseContrasts k = case_contrasts(c);
        const double cp = step_c(k.clean, M::None, 0, 10, 240), cb = step_c(k.clean, M::Ball, 0, 10, 240),
                     cs = step_c(k.clean, M::Scale, 0, 10, 240), cw = k.clean_width;
        const double ci = k.interior, cn = k.noisy_none, ct = k.noisy_both, cs_only = k.noisy_steps_only;
        planar.add(100 * (cp / 240 - 1));
        ball.add(100 * (cb / 240 - 1));
        scale.add(100 * (cs / 240 - 1));
        width.add(100 * (cw / 240 - 1));
        raw.add(100 * (cn / cw - 1));
        term.add(100 * (ct / cw - 1));
        pred.add(100 * (cs_only / cw - 1));
        all.add(100 * (ct / 240 - 1));
        interior.add(100 * (ci / 240 - 1));
        mean.add(100 * (0.5 * (ct + ci) / 240 - 1));
        std::printf("case %d.%d clean %.3f %.3f %.3f %.3f noisy %.3f %.3f interior %.3f\n", centre,
                    orientation, cp, cb, cs, cw, cn, ct, ci);
        std::fflush(stdout);
      }
    }
    for (const Summary* s : {&planar, &ball, &scale, &width, &raw, &term, &pred, &all, &interior, &mean}) s->print();
  }
  {
    const SweepRowShape row{0.2622, 1.0, true, 16, 30};
    std::mt19937_64 rng(1998);
    std::uniform_real_distribution<double> u(0, 1);
    Summary clean_w{"clean beads, general, width"}, raw{"noisy beads, share, no term"},
        term{"noisy beads, share, both terms"}, pred{"noisy beads, share, steps' term only"};
    int done = 0;
    const int bead_cases = std::min(cases, 16);
    for (int centre = 0; centre < 8; ++centre) {
      for (int orientation = 0; orientation < 8; ++orientation) {
        const SweepCase c = sweep_case(row, centre, orientation, rng, u);
        if (done++ >= bead_cases) continue;
        const CaseContrasts k = case_contrasts(c);
        const double cw = k.clean_width, ci = k.interior, cn = k.noisy_none, ct = k.noisy_both,
                     cs_only = k.noisy_steps_only;
        clean_w.add(100 * (cw / 240 - 1));
        raw.add(100 * (cn / cw - 1));
        term.add(100 * (ct / cw - 1));
        pred.add(100 * (cs_only / cw - 1));
        std::printf("bead %d.%d clean %.3f noisy %.3f %.3f interior %.3f\n", centre, orientation, cw, cn, ct, ci);
        std::fflush(stdout);
      }
    }
    for (const Summary* s : {&clean_w, &raw, &term, &pred}) s->print();
  }
}
