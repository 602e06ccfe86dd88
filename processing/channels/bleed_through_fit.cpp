#include "pinhole/processing/bleed_through_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace pinhole::processing {

namespace {

constexpr std::uint64_t kMinVoxels = 100;
constexpr double kBrightFraction = 0.5;
constexpr double kOutlierSds = 4.0;

struct Sums {
  double xx = 0, xy = 0, yy = 0;
  std::uint64_t n = 0;
};

}  // namespace

BleedThroughFit fit_bleed_through(const ChannelStack& own, const ChannelStack& other) {
  if (own.width != other.width || own.height != other.height ||
      own.planes.size() != other.planes.size()) {
    throw std::invalid_argument("the two channels of the single-dye stack differ in shape");
  }
  BleedThroughFit fit;
  fit.own_background = background_level(own);
  fit.other_background = background_level(other);
  fit.own_level = stack_percentile(own, 0.999) - fit.own_background;
  const double bright = fit.own_background + kBrightFraction * fit.own_level;
  if (!(fit.own_level > 0.0)) {
    throw std::invalid_argument("the dye's own channel shows nothing above its dark level");
  }
  // One pass collects the bright voxels (x: own, y: other, dark levels off).
  std::vector<std::pair<float, float>> voxels;
  for (std::size_t z = 0; z < own.planes.size(); ++z) {
    const auto& po = own.planes[z];
    const auto& pt = other.planes[z];
    for (std::size_t i = 0; i < po.size() && i < pt.size(); ++i) {
      if (po[i] < bright || po[i] >= own.max_value || pt[i] >= other.max_value) continue;
      voxels.emplace_back(static_cast<float>(po[i] - fit.own_background),
                          static_cast<float>(pt[i] - fit.other_background));
    }
  }
  auto fit_through_origin = [](const std::vector<std::pair<float, float>>& v, double keep_below,
                               double slope) {
    Sums s;
    for (const auto& [x, y] : v) {
      if (keep_below > 0.0 && std::abs(y - slope * x) > keep_below) continue;
      s.xx += double(x) * x, s.xy += double(x) * y, s.yy += double(y) * y;
      ++s.n;
    }
    return s;
  };
  Sums s = fit_through_origin(voxels, 0.0, 0.0);
  if (s.n < kMinVoxels) {
    throw std::invalid_argument(
        "only " + std::to_string(s.n) + " bright unsaturated voxels (at least " +
        std::to_string(kMinVoxels) + " are needed): the stack is saturated or too dim");
  }
  double slope = s.xy / s.xx;
  // Robust spread of the residuals: 1.4826 x their median absolute value.
  std::vector<float> residuals;
  residuals.reserve(voxels.size());
  for (const auto& [x, y] : voxels)
    residuals.push_back(static_cast<float>(std::abs(y - slope * x)));
  std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
  const double sd = std::max(0.5, 1.4826 * residuals[residuals.size() / 2]);
  s = fit_through_origin(voxels, kOutlierSds * sd, slope);
  slope = s.xy / s.xx;
  const double rss = std::max(0.0, s.yy - slope * s.xy);
  fit.slope = slope;
  fit.voxels = s.n;
  fit.standard_error = std::sqrt(rss / static_cast<double>(s.n - 1) / s.xx);
  return fit;
}

}  // namespace pinhole::processing
