#include "pinhole/processing/iso_series.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pinhole::processing {

IsoSeriesMeasurer::IsoSeriesMeasurer(Grid grid, const MeasureSettings& settings, std::vector<double> levels)
    : levels_(std::move(levels)) {
  if (levels_.empty()) throw std::invalid_argument("IsoSeriesMeasurer: no iso levels");
  std::vector<double> sorted = levels_;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (!std::isfinite(sorted[i])) throw std::invalid_argument("IsoSeriesMeasurer: iso levels must be finite");
    if (i > 0 && sorted[i] == sorted[i - 1]) {
      std::ostringstream os;
      os << "IsoSeriesMeasurer: iso level " << sorted[i] << " given twice";
      throw std::invalid_argument(os.str());
    }
  }
  measurers_.reserve(levels_.size());
  for (double level : levels_) {
    MeasureSettings at_level = settings;
    at_level.iso = level;
    measurers_.emplace_back(grid, at_level);
  }
}

void IsoSeriesMeasurer::push(int grid_index, double z_um, const SliceView& slice) {
  // The first measurer validates; the others see the same accepted slice.
  for (StreamingMeasurer& m : measurers_) m.push(grid_index, z_um, slice);
}

bool IsoSeriesMeasurer::complete() const { return measurers_.front().complete(); }

std::vector<MeasurementResult> IsoSeriesMeasurer::snapshot() {
  std::vector<MeasurementResult> out;
  for (StreamingMeasurer& m : measurers_) out.push_back(m.snapshot());
  return out;
}

std::vector<MeasurementResult> IsoSeriesMeasurer::result() const {
  std::vector<MeasurementResult> out;
  for (const StreamingMeasurer& m : measurers_) out.push_back(m.result());
  return out;
}

}  // namespace pinhole::processing
