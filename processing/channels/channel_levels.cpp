#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::processing {

namespace {
std::vector<std::uint64_t> histogram_of(const ChannelStack& stack, std::uint64_t& count) {
  std::vector<std::uint64_t> histogram(static_cast<std::size_t>(stack.max_value) + 1, 0);
  count = 0;
  for (const auto& plane : stack.planes) {
    for (const std::uint16_t v : plane) ++histogram[std::min<std::size_t>(v, histogram.size() - 1)];
    count += plane.size();
  }
  return histogram;
}

// The smallest value v with at least `rank` + 1 entries <= v.
int value_at_rank(const std::vector<std::uint64_t>& histogram, std::uint64_t rank) {
  std::uint64_t seen = 0;
  for (std::size_t v = 0; v < histogram.size(); ++v) {
    seen += histogram[v];
    if (seen > rank) return static_cast<int>(v);
  }
  return static_cast<int>(histogram.size()) - 1;
}
}  // namespace

double background_level(const ChannelStack& stack) {
  std::uint64_t count = 0;
  const std::vector<std::uint64_t> histogram = histogram_of(stack, count);
  if (count == 0) throw std::invalid_argument("background_level: the stack has no pixels");
  const int median = value_at_rank(histogram, count / 2);
  std::vector<std::uint64_t> deviations(histogram.size(), 0);
  for (std::size_t v = 0; v < histogram.size(); ++v) {
    deviations[static_cast<std::size_t>(std::abs(static_cast<int>(v) - median))] += histogram[v];
  }
  const double sd = std::max(1.0, 1.4826 * value_at_rank(deviations, count / 2));
  const int lo = std::max(0, static_cast<int>(std::floor(median - 3.0 * sd)));
  const int hi = std::min(stack.max_value, static_cast<int>(std::ceil(median + 3.0 * sd)));
  double sum = 0.0, n = 0.0;
  for (int v = lo; v <= hi; ++v) {
    sum += static_cast<double>(v) * static_cast<double>(histogram[static_cast<std::size_t>(v)]);
    n += static_cast<double>(histogram[static_cast<std::size_t>(v)]);
  }
  return sum / n;
}

double stack_percentile(const ChannelStack& stack, double fraction) {
  std::uint64_t count = 0;
  const std::vector<std::uint64_t> histogram = histogram_of(stack, count);
  if (count == 0) throw std::invalid_argument("stack_percentile: the stack has no pixels");
  return value_at_rank(
      histogram,
      std::min(count - 1, static_cast<std::uint64_t>(fraction * static_cast<double>(count))));
}

}  // namespace pinhole::processing
