#include "pinhole/sim/time_course.hpp"

#include <algorithm>
#include <cmath>

#include "pinhole/sim/specimen.hpp"

namespace pinhole::sim {

using drivers::ConfigNode;

double OsmoticChallenge::volume_factor(double t_s) const {
  if (t_s <= at_s) return 1.0;
  const double s = t_s - at_s;
  return 1.0 + (1.0 - std::exp(-s / swell_time_constant_s)) *
                   (regulated + (swell - regulated) * std::exp(-s / regulation_time_constant_s));
}

double OsmoticChallenge::peak_volume_factor() const {
  // Sampled finely over ten of the longer time constants; the curve is smooth.
  const double span = 10.0 * std::max(swell_time_constant_s, regulation_time_constant_s);
  double peak = 1.0;
  for (int i = 1; i <= 4000; ++i) peak = std::max(peak, volume_factor(at_s + span * i / 4000.0));
  return std::max(peak, 1.0 + regulated);
}

TimeCourse read_time_course(const ConfigNode& root) {
  TimeCourse course;
  if (auto node = root.optional_child("osmotic_challenge")) {
    node->allow_only({"at_s", "swell_pct", "regulated_pct", "swell_time_constant_s",
                      "regulation_time_constant_s", "capsule_coupling"});
    OsmoticChallenge c;
    c.at_s = node->number_in("at_s", 0.0, 1e7);
    c.swell = 0.01 * node->number_in("swell_pct", -50.0, 100.0);
    c.regulated =
        node->has("regulated_pct") ? 0.01 * node->number_in("regulated_pct", -50.0, 100.0) : 0.0;
    if (node->has("swell_time_constant_s"))
      c.swell_time_constant_s = node->number_in("swell_time_constant_s", 0.1, 1e6);
    if (node->has("regulation_time_constant_s")) {
      c.regulation_time_constant_s = node->number_in("regulation_time_constant_s", 0.1, 1e7);
    }
    if (node->has("capsule_coupling"))
      c.capsule_coupling = node->number_in("capsule_coupling", 0.0, 1.0);
    course.challenge = c;
  }
  if (root.has("drift_um_per_s"))
    course.drift_um_per_s = root.number_in("drift_um_per_s", 0.0, 10.0);
  if (root.has("time_step_s")) course.time_step_s = root.number_in("time_step_s", 0.001, 3600.0);
  return course;
}

Specimen posed_at(const Specimen& specimen, double t_s) {
  Specimen posed = specimen;
  const TimeCourse& course = specimen.time_course;
  const double cell = course.challenge ? course.challenge->volume_factor(t_s) : 1.0;
  const double capsule =
      course.challenge ? 1.0 + course.challenge->capsule_coupling * (cell - 1.0) : 1.0;
  for (SpecimenObject& object : posed.objects) {
    const Vec3 moved = t_s * object.drift_um_per_s;
    for (std::size_t k = 0; k < object.surfaces.size(); ++k) {
      Surface& s = object.surfaces[k];
      s.centre_um = s.centre_um + moved;
      if (object.kind == "bead") continue;
      // A chondron's surfaces[0] is its capsule's outer surface, surfaces[1] its
      // cell; an ellipsoid is a cell without a capsule.
      const bool outer_capsule = object.kind == "chondron" && k == 0;
      s.semi_axes_um = std::cbrt(outer_capsule ? capsule : cell) * s.semi_axes_um;
    }
  }
  return posed;
}

}  // namespace pinhole::sim
