#include "measure/object_assembly.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>

#include "measure/blur_correction.hpp"
#include "measure/correction_limits.hpp"
#include "measure/object_levels.hpp"

namespace pinhole::processing::mc {

namespace {

// The listed objects the limits of the correction changed, for the warnings.
struct LimitCounts {
  int below_resolution = 0, held = 0, sphericity_held = 0;
  double sphericity_max = 0;
  void warn(std::vector<std::string>& warnings, const CorrectionLimits* limits) const;
};

// Sphericity above 1 is held at 1; beyond this, more than the measurement's
// own errors on resolved objects (area and volume within about 0.6 %,
// docs/measurement.md "Accuracy") explain, it is also a warning.
constexpr double kSphericityTolerance = 0.01;

// What a shell's iso-surface encloses, as a body (a cavity's volume is
// negative: its body is the background it holds).
CorrectionLimits::Surface surface_of(const PatchSums& sums) {
  CorrectionLimits::Surface s{std::abs(sums.volume), sums.area, {}};
  for (int i = 0; i < 3; ++i) s.extent_um[i] = std::max(0.0, sums.hi[i] - sums.lo[i]);
  return s;
}

void LimitCounts::warn(std::vector<std::string>& warnings, const CorrectionLimits* limits) const {
  if (below_resolution > 0) {
    std::ostringstream os;
    os << "blur correction: " << below_resolution
       << " objects thinner (3 V / A) than twice the blur's widest sigma (" << std::setprecision(3)
       << limits->least_thickness_um() << " um): below resolution, listed uncorrected";
    warnings.push_back(os.str());
  }
  if (held > 0) {
    warnings.push_back("blur correction: held for " + std::to_string(held) +
                       " objects at what their iso-surface and the blur allow");
  }
  if (sphericity_held > 0) {
    std::ostringstream os;
    os << "sphericity of " << sphericity_held << " objects above 1 (at most "
       << std::setprecision(4) << sphericity_max
       << "): area and enclosed volume disagree; held at 1";
    warnings.push_back(os.str());
  }
}

}  // namespace

void assemble_objects(const AssemblyInput& in, MeasurementResult& res, std::map<std::uint64_t, int>* ids) {
  const LabelForest& forest = in.forest;
  const std::vector<SlabRecord>& slabs = in.slabs;
  struct Shell {
    PatchSums sums;
    bool started = false;
    double volume_correction = 0, area_correction = 0;
  };
  struct Object {
    std::uint64_t voxels = 0;
    bool border = false;
    bool open = false;
    bool has_origin = false;
    Vec3 origin;
    double volume = 0;
    std::map<std::uint64_t, Shell> shells;  // by background root key
    threshold::StepSums steps;  // its rim's, with per-object levels
  };
  std::map<std::uint64_t, Object> objects;  // by root key: (min z, raster order)
  for (std::size_t node = 0; node < forest.size(); ++node) {
    const ComponentInfo& info = in.components[node];
    if (!info.is_in) continue;
    Object& o = objects[forest.key_of(forest.find(int(node)))];
    o.voxels += info.voxels;
    o.border = o.border || info.edge;
    const int k = LabelForest::slice_of(forest.key_of(int(node)));
    if (!slabs[std::size_t(k)].measured || !slabs[std::size_t(k) + 1].measured) o.open = true;
  }
  if (in.levels) {
    for (int k = 0; k < in.slices.depth(); ++k) {
      for (const auto& [label, sums] : in.slices[k].step_labels) {
        objects[forest.root_key(LabelForest::key(k, label))].steps.add(sums);
      }
    }
  }
  for (const SlabRecord& slab : slabs) {
    if (!slab.measured) continue;
    for (std::size_t i = 0; i < slab.patches.size(); ++i) {
      const auto& [key, sums] = slab.patches[i];
      Object& o = objects[forest.root_key(key.object)];
      if (!o.has_origin) {
        o.origin = sums.origin;
        o.has_origin = true;
      }
      Shell& shell = o.shells[forest.root_key(key.background)];
      if (!shell.started) {
        shell.sums = PatchSums{};
        shell.sums.origin = o.origin;
        shell.started = true;
      }
      shell.sums.merge(sums);
      if (in.blur) {
        const auto [dv, da] = slab.folded ? std::pair{slab.corrections[i][0], slab.corrections[i][1]}
                                          : in.blur->correction(sums);
        shell.volume_correction += dv;
        shell.area_correction += da;
      }
    }
  }
  std::optional<CorrectionLimits> limits;
  if (in.blur) {
    double smoothing_z = 0;
    for (int k = 0; k < in.slices.depth(); ++k) {
      smoothing_z = std::max(smoothing_z, in.slices.smoothing_variance_z(k));
    }
    limits.emplace(in.blur->variance_at(smoothing_z));
  }
  LimitCounts counts;
  std::vector<ObjectMeasurement> listed;
  for (auto& [root, o] : objects) {
    if (o.shells.empty()) continue;
    const Shell* outer = nullptr;
    double volume = 0;
    for (const auto& [bg, shell] : o.shells) {
      volume += shell.sums.volume;
      if (!outer || shell.sums.volume > outer->sums.volume) outer = &shell;
    }
    ObjectMeasurement m;
    // Blur-bias correction (stage E), shell by shell.
    double outer_dv = 0, outer_da = 0;
    for (const auto& [bg, shell] : o.shells) {
      m.volume_correction_um3 += shell.volume_correction;
      if (&shell == outer) {
        outer_dv = shell.volume_correction;
        outer_da = shell.area_correction;
      }
    }
    m.iso = in.iso;
    // Its own level, to first order (counted with the corrections: the mesh
    // is the surface at the channel's level). The blur correction follows
    // the surface's size: for a ball it is proportional to the radius, so it
    // moves by dA / 2A of itself (its area part, ~ integral of H^2, not at all).
    const double shift = in.levels ? in.levels->shift(o.steps) : 0.0;
    auto dvolume_of = [](const Shell& sh) {
      const double size = sh.sums.area > 0 ? sh.sums.darea / (2 * sh.sums.area) : 0.0;
      return sh.sums.dvolume + sh.volume_correction * size;
    };
    if (in.levels) {
      double dvolume = 0;
      for (const auto& [bg, shell] : o.shells) dvolume += dvolume_of(shell);
      m.iso += shift;
      m.volume_correction_um3 += dvolume * shift;
      outer_dv += dvolume_of(*outer) * shift;
      outer_da += outer->sums.darea * shift;
    }
    bool held = false;
    if (limits && limits->below_resolution(surface_of(outer->sums))) {
      m.below_resolution = true;
      m.iso = in.iso;
      m.volume_correction_um3 = outer_dv = outer_da = 0;
    } else if (limits) {
      // Each shell's correction within what its body allows; what is taken
      // off is taken off the object's too (nothing moves where none bites).
      // A cavity below resolution (a noise hole) keeps its uncorrected
      // volume, as such an object would, without a warning of its own.
      for (const auto& [bg, shell] : o.shells) {
        const double dv = shell.volume_correction + (in.levels ? dvolume_of(shell) * shift : 0.0);
        const double corrected = shell.sums.volume + dv;
        const CorrectionLimits::Surface body = surface_of(shell.sums);
        const double kept = limits->held_volume(shell.sums.volume, body, corrected);
        if (kept == corrected) continue;
        held = held || !limits->below_resolution(body);
        m.volume_correction_um3 += kept - corrected;
        if (&shell == outer) outer_dv += kept - corrected;
      }
      const CorrectionLimits::Range a = limits->area(surface_of(outer->sums));
      const double area = outer->sums.area + outer_da;
      if (area < a.lo || area > a.hi) {
        held = true;
        outer_da = std::clamp(area, a.lo, a.hi) - outer->sums.area;
      }
    }
    m.volume_um3 = volume + m.volume_correction_um3;
    m.enclosed_volume_um3 = outer->sums.volume + outer_dv;
    m.area_um2 = outer->sums.area + outer_da;
    m.area_correction_um2 = outer_da;
    const PatchSums& os = outer->sums;
    for (int i = 0; i < 3; ++i) {
      const double origin_i = i == 0 ? o.origin.x : i == 1 ? o.origin.y : o.origin.z;
      m.centroid_um[i] = os.volume != 0 ? origin_i + os.q[i] / os.volume : origin_i;
      m.bbox_min_um[i] = os.lo[i];
      m.bbox_max_um[i] = os.hi[i];
    }
    m.voxels = o.voxels;
    m.sphericity = m.area_um2 > 0 && m.enclosed_volume_um3 > 0
                       ? std::cbrt(std::numbers::pi) * std::pow(6.0 * m.enclosed_volume_um3, 2.0 / 3.0) /
                             m.area_um2
                       : 0.0;
    const double sphericity = m.sphericity;
    m.sphericity = std::min(m.sphericity, 1.0);
    m.touches_border = o.border;
    m.closed = !o.open;
    if (m.volume_um3 < in.min_object_um3) {
      ++res.small_objects;
      continue;
    }
    counts.below_resolution += m.below_resolution ? 1 : 0;
    counts.held += held ? 1 : 0;
    if (sphericity > 1 + kSphericityTolerance) {
      ++counts.sphericity_held;
      counts.sphericity_max = std::max(counts.sphericity_max, sphericity);
    }
    m.id = int(listed.size()) + 1;
    if (ids) (*ids)[root] = m.id;
    listed.push_back(m);
  }
  res.objects = std::move(listed);
  counts.warn(res.warnings, limits ? &*limits : nullptr);
}

SurfaceMesh assemble_mesh(const std::vector<SlabRecord>& slabs, const LabelForest& forest,
                          const std::map<std::uint64_t, int>& ids) {
  SurfaceMesh out;
  std::unordered_map<std::uint64_t, std::uint32_t> index_of_name;
  for (const SlabRecord& slab : slabs) {
    for (const MeshTriangle& t : slab.mesh) {
      std::array<std::uint32_t, 3> tri{};
      for (int i = 0; i < 3; ++i) {
        auto [it, inserted] = index_of_name.try_emplace(t.name[i], std::uint32_t(out.vertices.size()));
        if (inserted) {
          const Vec3& p = t.position[i];
          out.vertices.push_back({float(p.x), float(p.y), float(p.z)});
        }
        tri[i] = it->second;
      }
      out.triangles.push_back(tri);
      const auto id = ids.find(forest.root_key(t.object_label));
      out.triangle_object.push_back(id == ids.end() ? 0 : id->second);
    }
  }
  return out;
}

}  // namespace pinhole::processing::mc
