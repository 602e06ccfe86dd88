#pragma once

// Worst, mean and spread of a row of signed errors (in %), for the hand-run
// diagnosis tools; each prints it its own way.

#include <algorithm>
#include <cmath>

namespace pinhole::processing::testing {

struct ErrorSummary {
  const char* name;
  double worst = 0, sum = 0, sum2 = 0;
  int n = 0;
  void add(double x) {
    worst = std::max(worst, std::abs(x));
    sum += x;
    sum2 += x * x;
    ++n;
  }
  double mean() const { return sum / n; }
  double sd() const { return std::sqrt(std::max(0.0, sum2 / n - mean() * mean())); }
};

}  // namespace pinhole::processing::testing
