// The assignment is the cheapest one: compared with every permutation.

#include "tracking/min_cost_assignment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace pinhole::processing::detail {
namespace {

double total(const std::vector<std::vector<double>>& costs, const std::vector<int>& columns) {
  double sum = 0;
  for (std::size_t r = 0; r < columns.size(); ++r)
    sum += costs[r][static_cast<std::size_t>(columns[r])];
  return sum;
}

TEST(MinCostAssignment, MatchesTheBestPermutation) {
  std::mt19937 rng(7);
  for (int n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 60; ++trial) {
      std::uniform_real_distribution<double> u(0.0, 10.0);
      std::vector<std::vector<double>> costs(n, std::vector<double>(n));
      for (auto& row : costs)
        for (double& c : row) c = trial % 3 == 0 ? std::round(u(rng)) : u(rng);  // ties too
      const std::vector<int> got = min_cost_assignment(costs);
      std::vector<int> sorted = got;
      std::sort(sorted.begin(), sorted.end());
      std::vector<int> perm(n);
      std::iota(perm.begin(), perm.end(), 0);
      ASSERT_EQ(sorted, perm) << "not a permutation, n " << n;
      double best = 1e300;
      do best = std::min(best, total(costs, perm));
      while (std::next_permutation(perm.begin(), perm.end()));
      EXPECT_NEAR(total(costs, got), best, 1e-9) << "n " << n << " trial " << trial;
    }
  }
}

TEST(MinCostAssignment, EmptyAndRefusedShapes) {
  EXPECT_TRUE(min_cost_assignment({}).empty());
  EXPECT_THROW(min_cost_assignment({{1.0, 2.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace pinhole::processing::detail
