#pragma once

// The contrast C (plateau - background) from the rim's slope (auto iso with
// gaussian-3d and a known blur; docs/measurement.md, "Auto iso with
// gaussian-3d", "The step contrast"): with the blur known, the smoothed
// data's steps across the level B + C/2 tell C without the object's interior,
// whose shot noise limits a plateau taken from it on small objects.
//
// A grid edge of length h along axis i that crosses the half-maximum of a
// blurred planar edge (normal n, sigma_n^2 = n^T Sigma n) at a uniform offset
// steps on average by C g(h |n_i| / sigma_n), g() = mean_step(). Two
// corrections, each derived and checked on its own (step_contrast_test.cpp):
//   curvature: on a curved surface the profile across the half-maximum is
//     wider: the gradient there is lower by the relative amount
//     curvature_reduction() (second order in the curvature, anisotropic blur,
//     principal curvatures), taken as a wider sigma_n;
//   noise: with stationary noise the steps of all the edges a grid line's
//     crossing involves sum on average to ((C g)^2 + v_d) / (C g), v_d the
//     variance of the smoothed noise's difference between neighbours along
//     the axis (the noise's extra crossings included: integrate over offsets).
// So C solves C sum g + sum(v_d / g) / C = sum |step| over the crossing edges.
//
// Streaming: StepAccumulator takes the smoothed slices in z order and keeps
// four of them; every edge whose value range meets a window of levels around
// a provisional level adds its step, g and v_d / g to difference arrays over
// level bins, so that the sums at any level in the window are read off (at
// the bins' resolution) once the last slice is in. Memory: four slices and the
// bins, whatever the stack's depth. The sums are added in a fixed order (z,
// then y, then x), so the result does not depend on how the slices arrived.
//
// Per object (StepSettings::attribute_level): every edge that crosses that
// level is also added to the 2-D component (4-connected, >= the level) of
// its brighter end, in that end's slice; each component's sums come out with
// its brightest pixel as an anchor, by which the measurer finds the object
// it lies in (docs/measurement.md, "Per-object level"). Memory: the runs at
// the level of the four slices held (not a label per pixel) and their
// components' sums.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace pinhole::processing::threshold {

// g(r) = 2 Phi(r) - 1 + 2 (phi(r) - phi(0)) / r: the mean step, over a uniform
// offset, of an edge of length r (in sigma_n) that crosses the half-maximum
// of a unit Gaussian-blurred step (-> phi(0) r for small r).
double mean_step(double r);
// The same for a blurred step whose profile has excess kurtosis `excess`
// (fourth cumulant / sigma_n^4; the discrete smoothing kernels' is not 0), to
// first order in it (Edgeworth): g(r) + excess / 24 * (2 / r) (phi(r) (r^2 - 1) + phi(0)).
double mean_step(double r, double excess);

// The fourth cumulant (um^4) of a symmetric discrete kernel (normalised
// weights, centre in the middle) on a grid of spacing h_um.
double fourth_cumulant(const std::vector<double>& weights, double h_um);

// Relative reduction of the gradient at the half-maximum of a blurred curved
// surface, to second order in its curvature:
//   rho = tr((K C)^2) / (4 sigma_n^2) - a^T K C K a,
// n the unit normal, K the shape operator (3 x 3, symmetric, in the tangent
// plane, convex > 0), Sigma = diag(sigma2) the blur, sigma_n^2 = n^T Sigma n,
// C = P Sigma P - (P Sigma n)(P Sigma n)^T / sigma_n^2 the blur's tangential
// covariance given its normal component, a = P Sigma n / sigma_n^2. (A ball of
// radius R under an isotropic blur sigma: sigma^2 / (2 R^2).)
double curvature_reduction(const std::array<double, 3>& n, const std::array<std::array<double, 3>, 3>& k,
                           const std::array<double, 3>& sigma2);

// The z weights SliceSmoother gives a slice in a stack of uniform spacing dz
// (exp(-d^2 / (2 sigma^2)) for |d| <= 3 sigma, normalised).
std::vector<double> uniform_z_weights(double sigma_um, double dz_um);

// What the smoothed noise (white noise of variance `variance` through the
// separable kernels, voxel sizes h) does to an edge along each axis i:
struct StepNoise {
  // v_d: the variance of the step (the difference between neighbours along i).
  std::array<double, 3> step_variance{};
  // The variance of the edge's gradient estimate (the mean of its two ends'
  // central differences), component j, for an edge along i: [i][j].
  std::array<std::array<double, 3>, 3> gradient_variance{};
  // The covariance of the gradient estimate's component i with the step
  // along i: an edge crosses the level with a chance that grows with its
  // step, so the crossing edges' gradients lean that way.
  std::array<double, 3> gradient_step_covariance{};
};
StepNoise step_noise(double variance, const std::array<std::vector<double>, 3>& kernels,
                     const std::array<double, 3>& h_um);

struct StepSettings {
  int width = 0, height = 0;
  double pixel_x_um = 0, pixel_y_um = 0;
  // The blur's variance per axis (the PSF's plus the smoothing's), um^2; z
  // without the smoothing's, which comes with each slice.
  std::array<double, 3> blur_variance_um2{};
  // The smoothing kernels' fourth cumulants per axis, um^4 (the PSF is taken
  // as Gaussian): the profile's excess kurtosis along n is
  // sum_a n_a^4 kappa_a / sigma_n^4.
  std::array<double, 3> fourth_cumulant_um4{};
  // The noise (zero: no noise terms), and the provisional contrast the
  // gradients' lean is scaled by (the step of a crossing edge ~ C g).
  StepNoise noise{};
  double provisional_contrast = 0;
  // Off: the noise's share of the steps only, normals taken as they come (for
  // the diagnosis).
  bool normal_noise = true;
  // The window of levels the sums are kept for, and its bins.
  double level_lo = 0, level_hi = 0;
  int bins = 4096;
  // How the curvature enters (the others are for the diagnosis and tests):
  // Scale: g (1 - rho), rho = curvature_reduction() (the default); Width: a
  // wider profile, sigma_n / (1 - rho); Ball: g (1 - sigma_n^2 H^2 / 2), the
  // ball's formula with the mean curvature H; None: the planar model.
  enum class Curvature { Scale, Width, Ball, None } curvature = Curvature::Scale;
  // Set: the edges crossing this level are summed per 2-D component too
  // (StepAccumulator::components()).
  std::optional<double> attribute_level;
};

struct StepSums {
  double steps = 0;     // sum |step|
  double expected = 0;  // sum g (curvature-corrected)
  double excess = 0;    // sum v_d / g
  double edges = 0;     // how many
  void add(const StepSums& o) {
    steps += o.steps;
    expected += o.expected;
    excess += o.excess;
    edges += o.edges;
  }
};

// C from sums at one level: the root of C sum g + sum (v_d / g) / C = sum |step|;
// nullopt without edges.
std::optional<double> contrast_of(const StepSums& sums);

// The edges of one 2-D component at StepSettings::attribute_level.
struct ComponentSteps {
  int slice = 0;           // the accumulator's slice count (0 = the first added)
  std::size_t anchor = 0;  // its brightest pixel (first in raster order on a tie), y * width + x
  StepSums sums;
};

// Per row of a slice: whether some value lies above the window's lowest
// level (level_lo), and some below its highest (level_hi). An edge within a
// row, or between two, can meet the window only if one of its rows has a
// value above level_lo and one a value below level_hi.
struct RowSides {
  std::vector<std::uint8_t> above, below;
};

class StepAccumulator {
 public:
  explicit StepAccumulator(StepSettings settings);

  // The next smoothed slice (z order) at z_um, with the z variance the
  // smoothing gave it. Returns a buffer no longer needed (empty until the
  // window is full), for reuse.
  std::vector<float> add(double z_um, double smoothing_variance_z_um2, std::vector<float> values);
  // The same with its rows' sides known (row_sides()): then only the rows
  // rows_read() names are read, and the others may hold anything.
  std::vector<float> add(double z_um, double smoothing_variance_z_um2, std::vector<float> values, RowSides sides);

  // Once the window is full: the buffer of the slice the next add() drops,
  // whose values are not read again, for the caller to fill with the next
  // slice (so that a step pass holds four slices, not five). Empty before.
  std::vector<float> buffer_to_refill();

  // Sides from each row's smallest and largest value (NaN ignored), or of
  // row y alone from its values, into sides.
  RowSides row_sides(const float* row_min, const float* row_max) const;
  void row_sides(const float* row, int y, RowSides& sides) const;
  // The rows (1 = read) of slice j that adding it and its neighbours reads,
  // from the sides of slices j - 2 .. j + 2 (sides(i); null beyond the
  // stack), for an accumulator whose slices are all added with sides: so a
  // caller that knows the sides in advance loads only those rows. Sides that
  // overstate a row (more 1s) give more rows, never fewer.
  void rows_read(int j, const std::function<const RowSides*(int)>& sides, std::vector<std::uint8_t>& read) const;

  // The sums over the edges that cross `level` (the centre of its bin);
  // nullopt outside the window.
  std::optional<StepSums> at(double level) const;

  // C from the edges crossing B + C/2, by fixed-point iteration from start;
  // nullopt when the level leaves the window or no edge crosses.
  std::optional<double> contrast(double background, double start) const;

  std::size_t slices_held() const;

  // With attribute_level: the components with edges, slice by slice, then in
  // raster order of their first pixel. Complete once the last slice is added.
  std::vector<ComponentSteps> components() const;

 private:
  struct Component {
    std::size_t anchor = 0;
    float brightest = 0;
    StepSums sums;
  };
  // A run of pixels at or above the attribution level in one row: [x0, x1),
  // with its provisional label, then its component.
  struct LevelRun {
    std::uint32_t x0, x1;
    std::int32_t label;
  };
  struct Slice {
    double z = 0, variance_z = 0;
    std::vector<float> v;
    int index = 0;                      // count of slices added before it
    // Attribution: the runs of pixels >= the level, row by row (row y's are
    // level_runs[row_runs[y] .. row_runs[y + 1])), each with its component.
    std::vector<LevelRun> level_runs;
    std::vector<std::uint32_t> row_runs;
    std::vector<Component> components;
    // The edge scans pass over rows wholly on one side of the window of levels.
    RowSides sides;
  };
  std::vector<float> add_slice(double z_um, double smoothing_variance_z_um2, std::vector<float> values,
                               RowSides* sides);
  void find_row_sides(Slice& s) const;
  static bool rows_miss_window(const RowSides& a, int ya, const RowSides& b, int yb);
  // label_components() passes over rows with nothing above level_lo (none
  // reaches the attribution level, which lies above it).
  bool skips_rows_below_level() const;
  void label_components(Slice& s) const;
  std::int32_t label_at(const Slice& s, std::size_t p) const;  // the component of a pixel >= the level
  void retire(Slice& s);  // its components into done_
  void edges_in_plane(int k);   // x and y edges of window slice k (1 or 2)
  void edges_along_z();         // z edges between window slices 1 and 2
  void edge(int k, std::size_t p, int axis, int k1, std::size_t p1);
  void derivatives(int k, std::size_t p, double g[3], double h[3][3]) const;
  void add_sums(double lo, double hi, double step, double expected, double excess);
  void attribute(int k, std::size_t p, int k1, std::size_t p1, double step, double expected, double excess);

  StepSettings s_;
  std::vector<Slice> window_;  // up to four consecutive slices, lowest first
  int added_ = 0;
  double bin_width_ = 0;
  // Difference arrays over bins: value at bin b = prefix sum to b.
  std::vector<double> d_steps_, d_expected_, d_excess_, d_edges_;
  std::vector<ComponentSteps> done_;  // components of the slices that left the window
};

}  // namespace pinhole::processing::threshold
