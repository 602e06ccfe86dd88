#include "measure/object_levels.hpp"

#include <cmath>

namespace pinhole::processing::mc {

std::optional<ObjectLevels> ObjectLevels::from_components(std::vector<threshold::ComponentSteps> components,
                                                          int auto_iso_stride, SliceTable& slices) {
  threshold::StepSums all;
  for (const auto& c : components) all.add(c.sums);
  const auto c_all = threshold::contrast_of(all);
  if (!c_all) return std::nullopt;
  for (auto& c : components) slices[c.slice * auto_iso_stride].step_anchors.push_back(c);
  return ObjectLevels(*c_all);
}

double ObjectLevels::shift(const threshold::StepSums& sums) const {
  const auto c = threshold::contrast_of(sums);
  if (!c || !(std::abs(*c - steps_all_) <= steps_all_ / 8)) return 0;
  return 0.25 * (*c - steps_all_);
}

void anchor_step_labels(SliceRecord& rec, const SliceLabels& labels, int width) {
  for (const auto& a : rec.step_anchors) {
    const int x = int(a.anchor % std::size_t(width)), y = int(a.anchor / std::size_t(width));
    const int l = labels.label_at(x + 1, y + 1);
    if (labels.is_in[std::size_t(l)]) rec.step_labels.emplace_back(l, a.sums);
  }
  rec.step_anchors = {};
}

}  // namespace pinhole::processing::mc
