#pragma once
// The assignment of rows to columns of a square cost matrix that minimises the
// total cost (the Hungarian method with potentials, O(n^3)).

#include <vector>

namespace pinhole::processing::detail {

// costs[r][c], every row the same length as the number of rows; returns the
// column assigned to each row.
std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& costs);

}  // namespace pinhole::processing::detail
