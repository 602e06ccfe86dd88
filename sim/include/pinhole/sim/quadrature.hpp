#pragma once
// Gauss-Legendre rules, used for the blur of small objects and for ground-truth
// areas and volumes of shapes without a closed form.

#include <vector>

namespace pinhole::sim {

struct QuadratureRule {
  std::vector<double> nodes;    // in [-1, 1]
  std::vector<double> weights;  // sum to 2
};

// n-point Gauss-Legendre rule on [-1, 1] (exact for polynomials of degree 2n - 1).
QuadratureRule gauss_legendre(int n);

}  // namespace pinhole::sim
