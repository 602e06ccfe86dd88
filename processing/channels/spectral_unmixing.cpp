#include "pinhole/processing/spectral_unmixing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace pinhole::processing {

namespace {
// A calibration on a channel pair with no real bleed-through fits values
// around 0 of either sign; below this it is no longer noise.
constexpr double kNegativeBleedThroughTolerance = 0.02;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}
}  // namespace

double MixingMatrix::condition_number() const {
  // Singular values of a 2 x 2 matrix from its Frobenius norm and determinant.
  double frobenius2 = 0.0;
  for (const auto& row : m)
    for (const double v : row) frobenius2 += v * v;
  const double det = std::abs(determinant());
  const double root = std::sqrt(std::max(0.0, frobenius2 * frobenius2 - 4.0 * det * det));
  const double smax = std::sqrt(0.5 * (frobenius2 + root));
  const double smin2 = 0.5 * (frobenius2 - root);
  if (!(smin2 > 0.0) || det == 0.0) return std::numeric_limits<double>::infinity();
  return smax / (det / smax);  // smin = det / smax, exact where smin2 loses digits
}

std::string mixing_matrix_problem(const MixingMatrix& matrix) {
  for (int c = 0; c < 2; ++c) {
    for (int d = 0; d < 2; ++d) {
      const double v = matrix.m[c][d];
      const std::string where = "entry [" + std::to_string(c) + "][" + std::to_string(d) + "]";
      if (!std::isfinite(v)) return where + " is not a finite number";
      if (c == d && std::abs(v - 1.0) > 1e-9) {
        return where + " is " + number(v) +
               ": the diagonal must be 1 (each dye in its own channel's units)";
      }
      if (c != d && v < -kNegativeBleedThroughTolerance) {
        return where + " is " + number(v) + ": bleed-through cannot be negative";
      }
    }
  }
  const double condition = matrix.condition_number();
  if (!std::isfinite(condition))
    return "the matrix is singular (determinant " + number(matrix.determinant()) + ")";
  if (condition > kMaxUnmixingCondition) {
    return "the matrix is near-singular (condition number " + number(condition) + ", limit " +
           number(kMaxUnmixingCondition) + "): the two channels do not tell the dyes apart";
  }
  return {};
}

void unmix_channels(ChannelStack& a, ChannelStack& b, const MixingMatrix& matrix,
                    const std::array<double, 2>& background) {
  if (const std::string problem = mixing_matrix_problem(matrix); !problem.empty()) {
    throw std::invalid_argument("mixing matrix: " + problem);
  }
  if (a.width != b.width || a.height != b.height || a.planes.size() != b.planes.size() ||
      a.max_value != b.max_value) {
    throw std::invalid_argument("unmixing needs two channels of the same shape and pixel type");
  }
  const double det = matrix.determinant();
  const double i00 = matrix.m[1][1] / det, i01 = -matrix.m[0][1] / det;
  const double i10 = -matrix.m[1][0] / det, i11 = matrix.m[0][0] / det;
  const double top = a.max_value;
  const auto clamp_round = [top](double v) {
    return static_cast<std::uint16_t>(std::clamp(std::floor(v + 0.5), 0.0, top));
  };
  for (std::size_t z = 0; z < a.planes.size(); ++z) {
    auto& pa = a.planes[z];
    auto& pb = b.planes[z];
    if (pa.size() != a.plane_pixels() || pb.size() != a.plane_pixels()) {
      throw std::invalid_argument("unmixing: plane " + std::to_string(z) +
                                  " has the wrong number of pixels");
    }
    for (std::size_t i = 0; i < pa.size(); ++i) {
      const double xa = pa[i] - background[0], xb = pb[i] - background[1];
      pa[i] = clamp_round(background[0] + i00 * xa + i01 * xb);
      pb[i] = clamp_round(background[1] + i10 * xa + i11 * xb);
    }
  }
}

}  // namespace pinhole::processing
