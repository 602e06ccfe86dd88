#include "tracking/min_cost_assignment.hpp"

#include <limits>
#include <stdexcept>

namespace pinhole::processing::detail {

std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& costs) {
  const int n = static_cast<int>(costs.size());
  for (const auto& row : costs) {
    if (static_cast<int>(row.size()) != n)
      throw std::invalid_argument("min_cost_assignment: the matrix is not square");
  }
  if (n == 0) return {};
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based arrays, index 0 a virtual column that seeds each augmentation.
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> row_of(n + 1, 0), way(n + 1, 0);
  for (int r = 1; r <= n; ++r) {
    row_of[0] = r;
    int col = 0;
    std::vector<double> min_to(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[col] = true;
      const int row = row_of[col];
      double delta = inf;
      int next = 0;
      for (int c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double reduced = costs[row - 1][c - 1] - u[row] - v[c];
        if (reduced < min_to[c]) {
          min_to[c] = reduced;
          way[c] = col;
        }
        if (min_to[c] < delta) {
          delta = min_to[c];
          next = c;
        }
      }
      for (int c = 0; c <= n; ++c) {
        if (used[c]) {
          u[row_of[c]] += delta;
          v[c] -= delta;
        } else {
          min_to[c] -= delta;
        }
      }
      col = next;
    } while (row_of[col] != 0);
    do {
      const int previous = way[col];
      row_of[col] = row_of[previous];
      col = previous;
    } while (col != 0);
  }
  std::vector<int> assigned(n, -1);
  for (int c = 1; c <= n; ++c) assigned[row_of[c] - 1] = c - 1;
  return assigned;
}

}  // namespace pinhole::processing::detail
