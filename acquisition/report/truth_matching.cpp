#include "pinhole/acquisition/report/truth_matching.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

namespace pinhole::acquisition {

namespace {

int layer_number(const std::string& compartment) {
  if (compartment.rfind("layer-", 0) != 0) return 0;
  try {
    return std::stoi(compartment.substr(6));
  } catch (const std::exception&) {
    return 0;
  }
}

struct Geometry {
  double volume = 0, area = 0;        // the record's: material volume, all its surfaces
  double enclosed = 0, outer_area = 0;
  bool shell = false;
};

// Outer-surface geometry of one object's compartments, from the nesting the
// names imply: a shell's record area is its outer plus its inner surface.
std::map<std::string, Geometry> object_geometry(const std::vector<const drivers::GroundTruth*>& records) {
  std::map<std::string, Geometry> g;
  for (const auto* r : records) {
    if (!g.count(r->compartment)) g[r->compartment] = {r->volume_um3, r->area_um2, r->volume_um3, r->area_um2, false};
  }
  std::map<int, std::string> layers;
  for (const auto& [name, geometry] : g) {
    if (const int k = layer_number(name); k > 0) layers[k] = name;
  }
  // Layers from the core out: each encloses the ones below it.
  const Geometry* below = nullptr;
  int previous = 0;
  for (const auto& [k, name] : layers) {
    Geometry& layer = g[name];
    if (below && k == previous + 1) {
      layer.enclosed = below->enclosed + layer.volume;
      layer.outer_area = layer.area - below->outer_area;
      layer.shell = true;
    }
    below = &layer;
    previous = k;
  }
  if (g.count("capsule") && g.count("cell")) {
    Geometry& capsule = g["capsule"];
    const Geometry& cell = g["cell"];
    capsule.enclosed = capsule.volume + cell.volume;
    capsule.outer_area = capsule.area - cell.area;
    capsule.shell = true;
  }
  return g;
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
}

bool inside(const std::array<double, 3>& p, const processing::ObjectMeasurement& o) {
  for (int i = 0; i < 3; ++i) {
    if (p[i] < o.bbox_min_um[i] || p[i] > o.bbox_max_um[i]) return false;
  }
  return true;
}

bool within_factor(double measured, double truth) {
  return measured > 0 && truth > 0 && measured <= kMatchVolumeFactor * truth && truth <= kMatchVolumeFactor * measured;
}

}  // namespace

std::vector<drivers::GroundTruth> in_stack_frame(std::vector<drivers::GroundTruth> truth,
                                             const std::array<double, 3>& origin_um) {
  for (auto& r : truth) {
    for (int i = 0; i < 3; ++i) r.centroid_um[i] -= origin_um[i];
  }
  return truth;
}

std::vector<TruthShape> truth_shapes(const std::vector<drivers::GroundTruth>& truth) {
  std::map<std::string, std::vector<const drivers::GroundTruth*>> by_object;
  for (const auto& r : truth) by_object[r.object].push_back(&r);
  std::map<std::string, std::map<std::string, Geometry>> geometry;
  for (const auto& [object, records] : by_object) geometry[object] = object_geometry(records);
  std::vector<TruthShape> shapes;
  for (const auto& r : truth) {
    const Geometry& g = geometry.at(r.object).at(r.compartment);
    shapes.push_back({r, g.enclosed, g.outer_area, g.shell});
  }
  return shapes;
}

std::vector<TruthMatch> match_channel(const std::string& dye,
                                      const std::vector<processing::ObjectMeasurement>& objects,
                                      const std::vector<TruthShape>& shapes) {
  std::vector<TruthMatch> matches(objects.size());
  std::vector<std::size_t> candidates;
  for (std::size_t j = 0; j < shapes.size(); ++j) {
    if (shapes[j].record.dye == dye) candidates.push_back(j);
  }
  const std::string dye_name = dye.empty() ? "whole-object" : "'" + dye + "'";

  struct Pair {
    double cost;
    std::size_t object, shape;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    matches[i].object_id = o.id;
    if (candidates.empty()) {
      matches[i].reason = fmt::format("the specimen has no {} compartment", dye_name);
      continue;
    }
    // The compartment of closest volume among those centred inside it, for the reason if none fits.
    const TruthShape* nearest_size = nullptr;
    double nearest_ratio = 0;
    for (const std::size_t j : candidates) {
      const TruthShape& t = shapes[j];
      if (!inside(t.record.centroid_um, o)) continue;
      const double ratio = std::abs(std::log(o.volume_um3 / t.record.volume_um3));
      if (!nearest_size || ratio < nearest_ratio) nearest_size = &t, nearest_ratio = ratio;
      if (!within_factor(o.volume_um3, t.record.volume_um3) ||
          !within_factor(o.enclosed_volume_um3, t.enclosed_volume_um3)) {
        continue;
      }
      // Both volumes count: concentric compartments differ in one or the other.
      // The centre offset, in units of the compartment's size, breaks ties between neighbours.
      const double radius = std::cbrt(3.0 * t.enclosed_volume_um3 / (4.0 * M_PI));
      const double cost = std::abs(std::log(o.volume_um3 / t.record.volume_um3)) +
                          std::abs(std::log(o.enclosed_volume_um3 / t.enclosed_volume_um3)) +
                          distance(o.centroid_um, t.record.centroid_um) / radius;
      pairs.push_back({cost, i, j});
    }
    if (!nearest_size) {
      matches[i].reason = fmt::format("no {} compartment has its centre inside this object", dye_name);
    } else {
      matches[i].reason = fmt::format(
          "no {} compartment centred inside it is within {}x of its volume and enclosed volume "
          "(closest: {}, {:.1f} um3 material, {:.1f} um3 enclosed; measured {:.1f} and {:.1f})",
          dye_name, kMatchVolumeFactor, nearest_size->label(), nearest_size->record.volume_um3,
          nearest_size->enclosed_volume_um3, o.volume_um3, o.enclosed_volume_um3);
    }
  }
  // Best pairs first; a compartment and an object are each used once.
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
  std::vector<bool> shape_taken(shapes.size(), false);
  std::vector<bool> had_pair(objects.size(), false);
  for (const Pair& p : pairs) {
    had_pair[p.object] = true;
    if (matches[p.object].truth || shape_taken[p.shape]) continue;
    matches[p.object].truth = &shapes[p.shape];
    matches[p.object].reason.clear();
    shape_taken[p.shape] = true;
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!matches[i].truth && had_pair[i]) {
      matches[i].reason = fmt::format("every {} compartment that fits it matched another object better", dye_name);
    }
  }
  return matches;
}

}  // namespace pinhole::acquisition
