#include "measure/object_assembly.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "measure/blur_correction.hpp"
#include "measure/object_levels.hpp"

namespace pinhole::processing::mc {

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
    if (in.levels) {
      // Its own level, to first order (counted with the corrections: the
      // mesh is the surface at the channel's level). The blur correction
      // follows the surface's size: for a ball it is proportional to the
      // radius, so it moves by dA / 2A of itself (its area part, ~ integral
      // of H^2, not at all).
      const double shift = in.levels->shift(o.steps);
      auto dvolume_of = [](const Shell& sh) {
        const double size = sh.sums.area > 0 ? sh.sums.darea / (2 * sh.sums.area) : 0.0;
        return sh.sums.dvolume + sh.volume_correction * size;
      };
      double dvolume = 0;
      for (const auto& [bg, shell] : o.shells) dvolume += dvolume_of(shell);
      m.iso += shift;
      m.volume_correction_um3 += dvolume * shift;
      outer_dv += dvolume_of(*outer) * shift;
      outer_da += outer->sums.darea * shift;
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
    m.touches_border = o.border;
    m.closed = !o.open;
    if (m.volume_um3 < in.min_object_um3) {
      ++res.small_objects;
      continue;
    }
    m.id = int(listed.size()) + 1;
    if (ids) (*ids)[root] = m.id;
    listed.push_back(m);
  }
  res.objects = std::move(listed);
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
