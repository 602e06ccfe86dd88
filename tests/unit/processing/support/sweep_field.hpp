#pragma once

// The fields of the accuracy sweep's "fields of 4" rows: several sweep cases
// of one row shape, each in its own cell of a 2-column layout, rendered as one
// stack. Shared by the sweep (measure_accuracy_sweep_test.cpp) and the fields'
// diagnosis (measure_fields_diagnosis.cpp), so both see the same draws.

#include <algorithm>
#include <random>
#include <vector>

#include "support/sweep_case.hpp"

namespace pinhole::processing::testing {

struct SweepField {
  PhantomSpec spec;              // the whole field
  std::vector<Ellipsoid> truth;  // one per cell, in field coordinates
  int cell_w = 0, cell_h = 0;    // cell i spans x [(i % 2) cell_w, +cell_w), y [(i / 2) cell_h, +cell_h)
};

// Field `field` of a row: per_field sweep cases (every cell keeps its case's
// blur margin, so the objects are separate), with the first case's photons
// and noise seed for the whole field. rng and u advance as the sweep's loop
// over fields 0, 1, ... expects.
inline SweepField sweep_field(const SweepRowShape& row, int field, int per_field, std::mt19937_64& rng,
                              std::uniform_real_distribution<double>& u) {
  std::vector<SweepCase> cases;
  for (int i = 0; i < per_field; ++i) {
    cases.push_back(sweep_case(row, field % 8, per_field * (field / 8) + i, rng, u));
  }
  SweepField f;
  f.spec = cases[0].spec;
  f.spec.depth = 0;
  for (const auto& c : cases) {
    f.cell_w = std::max(f.cell_w, c.spec.width);
    f.cell_h = std::max(f.cell_h, c.spec.height);
    f.spec.depth = std::max(f.spec.depth, c.spec.depth);
  }
  f.spec.width = 2 * f.cell_w;
  f.spec.height = ((per_field + 1) / 2) * f.cell_h;
  for (int i = 0; i < per_field; ++i) {
    Ellipsoid e = cases[std::size_t(i)].ellipsoid;
    e.center_um[0] += (i % 2) * f.cell_w * f.spec.pixel_x_um;
    e.center_um[1] += (i / 2) * f.cell_h * f.spec.pixel_y_um;
    f.truth.push_back(e);
  }
  return f;
}

}  // namespace pinhole::processing::testing
