// How much could the blurred rim tell about the contrast? (Not a test; run by
// hand, about 30 s.) On the 64 cases of the sweep's photon-limited ellipsoid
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
//   gradient  C from the steps of the smoothed data across the iso with the
//             blur known (gradient_contrast(); no shape needed);
//   grad+int  C = the mean of gradient and interior (nearly independent);
//   g+i,unb   the same with the gradient's noise-free bias divided out, known
//             only from the phantom: what a model of that bias could reach;
//   g(H)+int  grad+int with the ball's curvature reduction of the gradient
//             (1 - sigma_n^2 H^2 / 2, H from the smoothed level set per edge);
//   gv+int, g(H)v+int  the same two with the noise's share of the steps taken
//             out (step_noise in gradient_contrast());
// (GRN lines: the steps' C with normals and curvature from the noise-free
// phantom, to tell the normals' share of the noise bias from the steps');
// and the volume error's noise share at other levels B + a C (the interior's
// C), as measured minus noise-free at the true 10 + 240 a: how much a level
// below half-maximum would cut the contrast's leverage (a != 1/2 would need a
// level-aware blur correction; the noise-free residual is not part of it).
//
//   build/tools/diagnosis/processing_measure_rim_information_diagnosis

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "pinhole/processing/estimate_iso.hpp"
#include "support/error_summary.hpp"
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

struct Summary : ErrorSummary {
  void print() const {
    std::printf("%-9s worst volume %.3f mean %+.3f sd %.3f (%d cases)\n", name, worst, mean(), sd(), n);
  }
};


// The contrast from the smoothed data's steps across the iso, with the blur
// known: a grid edge along axis i crossing the iso of a planar edge (normal n,
// sigma_n^2 = n^T Sigma n, Sigma = the PSF's plus the smoothing's) at a
// uniform offset steps on average by C g(h |n_i| / sigma_n),
// g(r) = 2 Phi(r) - 1 + 2 (phi(r) - phi(0)) / r; C = sum |step| / sum g, the
// normal from the smoothed data's central differences, 3 fixed-point
// iterations of the level. Planar model: on a curved object the gradient at
// the half-maximum is lower (a ball of radius R under an isotropic blur sigma:
// by sigma^2 / (2 R^2)); curvature = true divides that out per edge. A plain sampled Gaussian
// (sigma 0.25 um, the measurer's default), not the measurer's smoother.
// The 16-bit data smoothed by a sampled Gaussian of sigma_um per axis.
std::vector<double> smoothed(const Phantom& ph, double step_z, double sigma_um) {
  const int W = ph.grid.width, H = ph.grid.height, D = ph.grid.depth;
  const std::size_t plane = std::size_t(W) * H;
  const double hs[3] = {ph.grid.pixel_x_um, ph.grid.pixel_y_um, step_z};
  std::vector<double> S(plane * D), T(S.size());
  for (int k = 0; k < D; ++k)
    for (std::size_t p = 0; p < plane; ++p) S[k * plane + p] = ph.slices16[k][p];
  const int dims[3] = {W, H, D};
  const std::size_t strides[3] = {1, std::size_t(W), plane};
  for (int ax = 0; ax < 3; ++ax) {
    const double sv = sigma_um / hs[ax];
    const int rad = int(std::ceil(4 * sv));
    std::vector<double> kw(2 * rad + 1);
    double ks = 0;
    for (int j = -rad; j <= rad; ++j) ks += kw[j + rad] = std::exp(-0.5 * j * j / (sv * sv));
    for (double& x : kw) x /= ks;
    for (std::size_t at = 0; at < S.size(); ++at) {
      const int c = int((at / strides[ax]) % std::size_t(dims[ax]));
      double acc = 0;
      for (int j = -rad; j <= rad; ++j) {
        const int cc = std::clamp(c + j, 0, dims[ax] - 1);
        acc += kw[j + rad] * S[at + (long(cc) - c) * long(strides[ax])];
      }
      T[at] = acc;
    }
    S.swap(T);
  }
  return S;
}

// Normals and curvature from normals_from's smoothed data when given (the
// noise-free phantom: is the noise's bias in the normals or in the steps?),
// else from ph's; steps always from ph's.
double gradient_contrast(const Phantom& ph, double b, double c0, double step_z,
                         bool curvature = false, const Phantom* normals_from = nullptr,
                         double noise_variance = 0) {
  const int W = ph.grid.width, H = ph.grid.height, D = ph.grid.depth;
  const std::size_t plane = std::size_t(W) * H;
  const double hs[3] = {ph.grid.pixel_x_um, ph.grid.pixel_y_um, step_z};
  const std::size_t strides[3] = {1, std::size_t(W), plane};
  const double sg = 0.25;
  const std::vector<double> S = smoothed(ph, step_z, sg);
  const std::vector<double> N = normals_from ? smoothed(*normals_from, step_z, sg) : S;
  double var[3];
  for (int i = 0; i < 3; ++i) var[i] = ph.blur_sigma_um[i] * ph.blur_sigma_um[i] + sg * sg;
  auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); };
  auto grad = [&](std::size_t at, double* g) {
    for (int i = 0; i < 3; ++i) g[i] = (N[at + strides[i]] - N[at - strides[i]]) / (2 * hs[i]);
  };
  // The noise's share: on a linear profile with stationary noise, the steps
  // of all crossing edges (the noise's extra crossings too) sum on average to
  // (G h)^2 + v_d over G h each, v_d the variance of the smoothed noise's
  // difference between neighbours along the axis: 2 var_s (1 - rho_i),
  // rho_i = exp(-h_i^2 / (4 sigma_g^2)), var_s = v prod h_j / (2 sqrt(pi) sigma_g).
  double var_s = noise_variance;
  for (int j = 0; j < 3; ++j) var_s *= hs[j] / (2 * std::sqrt(std::numbers::pi) * sg);
  double v_d[3];
  for (int j = 0; j < 3; ++j) v_d[j] = 2 * var_s * (1 - std::exp(-hs[j] * hs[j] / (4 * sg * sg)));
  double c = c0;
  for (int it = 0; it < 3; ++it) {
    const double t = b + 0.5 * c;
    double num = 0, den = 0, excess = 0;
    for (int k = 2; k + 2 < D; ++k)
      for (int y = 2; y + 2 < H; ++y)
        for (int x = 2; x + 2 < W; ++x) {
          const std::size_t at = k * plane + std::size_t(y) * W + x;
          for (int i = 0; i < 3; ++i) {
            const double s0 = S[at], s1 = S[at + strides[i]];
            if ((s0 - t) * (s1 - t) >= 0) continue;
            double g0[3], g1[3], g[3], gg = 0;
            grad(at, g0);
            grad(at + strides[i], g1);
            for (int j = 0; j < 3; ++j) {
              g[j] = 0.5 * (g0[j] + g1[j]);
              gg += g[j] * g[j];
            }
            if (!(gg > 0)) continue;
            double sn2 = 0;
            for (int j = 0; j < 3; ++j) sn2 += g[j] * g[j] / gg * var[j];
            const double r = hs[i] * std::abs(g[i]) / std::sqrt(gg) / std::sqrt(sn2);
            if (r < 0.05) continue;  // an edge nearly in the surface: no step to speak of
            double factor = 1;
            if (curvature) {
              // The ball's reduction 1 - sigma_n^2 H^2 / 2 with H from the level
              // set at the edge: 2 H = -(tr Hs - n Hs n) / |g| (convex > 0).
              double tr = 0, nhn = 0;
              for (int a = 0; a < 3; ++a) {
                for (int c2 = 0; c2 < 3; ++c2) {
                  double hab = 0;
                  for (std::size_t end : {at, at + strides[i]}) {
                    if (a == c2) {
                      hab += (N[end + strides[a]] - 2 * N[end] + N[end - strides[a]]) / (hs[a] * hs[a]);
                    } else {
                      hab += (N[end + strides[a] + strides[c2]] - N[end + strides[a] - strides[c2]] -
                              N[end - strides[a] + strides[c2]] + N[end - strides[a] - strides[c2]]) /
                             (4 * hs[a] * hs[c2]);
                    }
                  }
                  hab *= 0.5;
                  if (a == c2) tr += hab;
                  nhn += g[a] * hab * g[c2] / gg;
                }
              }
              const double h_mean = -0.5 * (tr - nhn) / std::sqrt(gg);
              factor = 1 - 0.5 * sn2 * h_mean * h_mean;
            }
            const double g_r = factor * (2 * Phi(r) - 1 + 2 * (phi(r) - phi(0)) / r);
            num += std::abs(s1 - s0);
            den += g_r;
            excess += v_d[i] / g_r;
          }
        }
    // c den + excess / c = num
    c = (num + std::sqrt(std::max(0.0, num * num - 4 * den * excess))) / (2 * den);
  }
  return c;
}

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
      {
        static Summary gs{"gradient"};
        const double cg0 = gradient_contrast(clean, 10, 240, row.step_z_um);
        const double cgc = gradient_contrast(clean, 10, 240, row.step_z_um, true);
        const double cgk = gradient_contrast(ph, b, c_interior, row.step_z_um, true);
        const double dvk = volume_error(ph, e, b + 0.25 * (cgk + c_interior));
        const double cgn = gradient_contrast(ph, b, c_interior, row.step_z_um, false, &clean);
        const double cgkn = gradient_contrast(ph, b, c_interior, row.step_z_um, true, &clean);
        std::printf("GRN noisy, noise-free normals: planar %.2f curvature-reduced %.2f\n", cgn, cgkn);
        const double nv = 0.5 * (est.background_variance + est.plateau_variance);
        const double cgv = gradient_contrast(ph, b, c_interior, row.step_z_um, false, nullptr, nv);
        const double cgkv = gradient_contrast(ph, b, c_interior, row.step_z_um, true, nullptr, nv);
        const double dvv = volume_error(ph, e, b + 0.25 * (cgv + c_interior));
        const double dvkv = volume_error(ph, e, b + 0.25 * (cgkv + c_interior));
        static Summary vs{"gv+int"}, kvs{"g(H)v+int"};
        vs.add(dvv);
        kvs.add(dvkv);
        std::printf("GRV noise share out: planar %.2f curvature-reduced %.2f dV %+.3f %+.3f\n", cgv, cgkv, dvv, dvkv);
        if (centre == 7 && orientation == 7) {
          vs.print();
          kvs.print();
        }
        static Summary ks{"g(H)+int"};
        ks.add(dvk);
        std::printf("GRC clean C %.2f curvature-corrected %.2f noisy %.2f dV (with interior) %+.3f\n", cg0,
                    cgc, cgk, dvk);
        if (centre == 7 && orientation == 7) ks.print();
        const double cg = gradient_contrast(ph, b, c_interior, row.step_z_um);
        const double dvg = volume_error(ph, e, b + 0.5 * cg);
        // Averaged with the interior's (the two are nearly independent); and
        // the same with the gradient's noise-free bias taken out (known only
        // from the phantom: what a model of that bias could reach).
        const double dvm = volume_error(ph, e, b + 0.25 * (cg + c_interior));
        const double dvo = volume_error(ph, e, b + 0.25 * (cg * 240 / cg0 + c_interior));
        static Summary ms{"grad+int"}, os{"g+i,unb"};
        gs.add(dvg);
        ms.add(dvm);
        os.add(dvo);
        std::printf("GR clean C %.2f noisy C %.2f (interior %.2f) dV %+.3f mean %+.3f unbiased %+.3f\n",
                    cg0, cg, c_interior, dvg, dvm, dvo);
        if (centre == 7 && orientation == 7) {
          gs.print();
          ms.print();
          os.print();
        }
      }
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
