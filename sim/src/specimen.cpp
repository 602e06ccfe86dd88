#include "pinhole/sim/specimen.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {

using drivers::ConfigNode;

double RadialPerturbation::factor(const Vec3& u) const {
  if (amplitude == 0.0) return 1.0;
  double f = 0.0;
  for (const Wave& w : waves) f += w.weight * std::cos(dot(w.direction, u) + w.phase);
  return 1.0 + amplitude * f;
}

RadialPerturbation RadialPerturbation::random(double amplitude, std::uint64_t key) {
  RadialPerturbation p;
  p.amplitude = amplitude;
  CounterRng rng(key);
  constexpr int kWaves = 6;
  double total = 0.0;
  for (int i = 0; i < kWaves; ++i) {
    // Random direction, frequency 1.5..3.5 rad per unit length: a few smooth bumps.
    const double mu = 2.0 * rng.uniform() - 1.0, phi = 2.0 * M_PI * rng.uniform();
    const double st = std::sqrt(1.0 - mu * mu);
    const double frequency = 1.5 + 2.0 * rng.uniform();
    RadialPerturbation::Wave w;
    w.direction = frequency * Vec3{st * std::cos(phi), st * std::sin(phi), mu};
    w.phase = 2.0 * M_PI * rng.uniform();
    w.weight = 0.5 + rng.uniform();
    total += w.weight;
    p.waves.push_back(w);
  }
  for (auto& w : p.waves) w.weight /= total;
  return p;
}

double Surface::scale_at(const Vec3& p) const {
  if (perturbation.amplitude == 0.0) return 1.0;
  const Vec3 d = p - centre_um;
  const Vec3 local = transpose(rotation) * d;
  Vec3 u{local[0] / semi_axes_um[0], local[1] / semi_axes_um[1], local[2] / semi_axes_um[2]};
  const double n = norm(u);
  if (n == 0.0) return 1.0;
  return perturbation.factor((1.0 / n) * u);
}

double Surface::max_extent_um() const {
  return *std::max_element(semi_axes_um.begin(), semi_axes_um.end()) *
         (1.0 + std::abs(perturbation.amplitude));
}

std::vector<std::string> Specimen::dyes() const {
  std::set<std::string> names;
  for (const auto& object : objects)
    for (const auto& c : object.compartments)
      for (const auto& d : c.dyes) names.insert(d.dye);
  return {names.begin(), names.end()};
}

namespace {

Vec3 read_vec3(const ConfigNode& node, bool positive) {
  const std::vector<double> v = node.as_numbers();
  if (v.size() != 3) node.fail(fmt::format("must be a list of 3 numbers (got {})", v.size()));
  if (positive && !(v[0] > 0 && v[1] > 0 && v[2] > 0)) node.fail("must all be > 0");
  return {v[0], v[1], v[2]};
}

std::string read_dye(const ConfigNode& node, const drivers::DyeLibrary& library) {
  const std::string name = node.as_string();
  const drivers::Dye* dye = library.find(name);
  if (!dye) {
    std::string known;
    for (const auto& [n, d] : library.dyes()) known += (known.empty() ? "" : ", ") + n;
    node.fail(fmt::format("names unknown dye '{}' (known: {})", name, known));
  }
  return dye->name;
}

// A uniformly random rotation (Shoemake's quaternion method).
Mat3 random_rotation(CounterRng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double w = a * std::sin(2 * M_PI * u2), x = a * std::cos(2 * M_PI * u2),
               y = b * std::sin(2 * M_PI * u3), z = b * std::cos(2 * M_PI * u3);
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

Mat3 read_orientation(const ConfigNode& entry, CounterRng& rng) {
  const auto node = entry.optional_child("orientation_deg");
  if (!node) return identity();
  if (node->is_scalar()) {
    if (node->as_string() != "random") node->fail("must be [yaw, pitch, roll] or 'random'");
    return random_rotation(rng);
  }
  return rotation_from_degrees(read_vec3(*node, false));
}

double read_spread_pct(const ConfigNode& entry, const char* key) {
  return entry.has(key) ? entry.number_in(key, 0.0, 30.0) : 0.0;
}

// Factor 1 + sd * N(0,1), kept positive.
double draw_spread(double sd_pct, CounterRng& rng) {
  if (sd_pct == 0.0) return 1.0;
  return std::max(0.3, 1.0 + 0.01 * sd_pct * rng.normal());
}

double read_concentration(const ConfigNode& node) {
  return node.has("concentration") ? node.number_in("concentration", 0.0, 1000.0) : 1.0;
}

// Builds one object of entry `entry` (shape only; the centre is set by the caller).
SpecimenObject build_object(const ConfigNode& entry, const std::string& type,
                            const drivers::DyeLibrary& library, CounterRng& rng,
                            std::uint64_t object_key) {
  SpecimenObject object;
  object.kind = type;
  object.union_name = "whole";
  const Mat3 rotation = read_orientation(entry, rng);
  if (type == "bead") {
    const double diameter = entry.number_in("diameter_um", 0.005, 1000.0) *
                            draw_spread(read_spread_pct(entry, "diameter_sd_pct"), rng);
    const double radius = 0.5 * diameter;
    const double concentration = read_concentration(entry);
    if (entry.has("dyes") == entry.has("layers")) {
      entry.fail("needs exactly one of 'dyes' (uniform bead) or 'layers' (alternating layers)");
    }
    if (auto dyes = entry.optional_child("dyes")) {
      Surface s;
      s.rotation = rotation;
      s.semi_axes_um = {radius, radius, radius};
      object.surfaces.push_back(s);
      Compartment c{"whole", 0, -1, {}};
      for (const ConfigNode& d : dyes->elements())
        c.dyes.push_back({read_dye(d, library), concentration});
      if (c.dyes.empty()) dyes->fail("must name at least one dye");
      object.compartments.push_back(c);
    } else {
      const ConfigNode layers = entry.child("layers");
      layers.allow_only({"count", "thickness_um", "dyes"});
      const long long count = layers.integer("count");
      if (count < 1 || count > 100) layers.child("count").fail("must be between 1 and 100");
      std::vector<std::string> layer_dyes;
      for (const ConfigNode& d : layers.child("dyes").elements())
        layer_dyes.push_back(read_dye(d, library));
      if (layer_dyes.empty()) layers.child("dyes").fail("must name at least one dye");
      // Radii from the outside in; all layers but the core have thickness_um.
      const double thickness = layers.has("thickness_um") ? layers.positive("thickness_um")
                                                          : radius / static_cast<double>(count);
      if (thickness * static_cast<double>(count - 1) >= radius) {
        layers.child("thickness_um")
            .fail(fmt::format("leaves no core: {} layers of {} µm exceed the radius {} µm", count,
                              thickness, radius));
      }
      for (long long k = 0; k < count; ++k) {
        Surface s;
        s.rotation = rotation;
        const double r = radius - thickness * static_cast<double>(k);
        s.semi_axes_um = {r, r, r};
        object.surfaces.push_back(s);
      }
      // layer-1 is the core, layer-<count> the outermost; dyes alternate from the core out.
      for (long long k = 0; k < count; ++k) {
        const int outer = static_cast<int>(count - 1 - k);
        const int inner = k == 0 ? -1 : outer + 1;
        object.compartments.push_back({fmt::format("layer-{}", k + 1),
                                       outer,
                                       inner,
                                       {{layer_dyes[k % layer_dyes.size()], concentration}}});
      }
    }
  } else if (type == "ellipsoid") {
    const double spread = draw_spread(read_spread_pct(entry, "semi_axes_sd_pct"), rng);
    Surface s;
    s.rotation = rotation;
    s.semi_axes_um = spread * read_vec3(entry.child("semi_axes_um"), true);
    if (entry.has("irregularity")) {
      s.perturbation = RadialPerturbation::random(entry.number_in("irregularity", 0.0, 0.3),
                                                  combine(object_key, 1));
    }
    object.surfaces.push_back(s);
    Compartment c{"whole", 0, -1, {}};
    const double concentration = read_concentration(entry);
    for (const ConfigNode& d : entry.child("dyes").elements())
      c.dyes.push_back({read_dye(d, library), concentration});
    if (c.dyes.empty()) entry.child("dyes").fail("must name at least one dye");
    object.compartments.push_back(c);
  } else {  // chondron
    object.union_name = "chondron";
    const double spread = draw_spread(read_spread_pct(entry, "semi_axes_sd_pct"), rng);
    const ConfigNode cell = entry.child("cell");
    cell.allow_only({"semi_axes_um", "dye", "concentration"});
    const ConfigNode capsule = entry.child("capsule");
    capsule.allow_only({"thickness_um", "dye", "concentration", "irregularity"});
    const Vec3 cell_axes = spread * read_vec3(cell.child("semi_axes_um"), true);
    const double thickness = capsule.positive("thickness_um");
    const double irregularity =
        capsule.has("irregularity") ? capsule.number_in("irregularity", 0.0, 0.3) : 0.0;
    Surface outer;
    outer.rotation = rotation;
    outer.semi_axes_um = {cell_axes[0] + thickness, cell_axes[1] + thickness,
                          cell_axes[2] + thickness};
    // The capsule must stay outside the cell everywhere: (1 - amplitude)(a + t) > a.
    const double min_axis = *std::min_element(cell_axes.begin(), cell_axes.end());
    if (irregularity > 0 &&
        (1.0 - irregularity) * (min_axis + thickness) <= min_axis + 0.1 * thickness) {
      capsule.child("irregularity")
          .fail(fmt::format("is too large for a {} µm capsule around a {} µm semi-axis (the "
                            "capsule would cut the cell)",
                            thickness, min_axis));
    }
    if (irregularity > 0)
      outer.perturbation = RadialPerturbation::random(irregularity, combine(object_key, 2));
    Surface inner;
    inner.rotation = rotation;
    inner.semi_axes_um = cell_axes;
    object.surfaces = {outer, inner};
    object.compartments.push_back(
        {"cell", 1, -1, {{read_dye(cell.child("dye"), library), read_concentration(cell)}}});
    object.compartments.push_back(
        {"capsule",
         0,
         1,
         {{read_dye(capsule.child("dye"), library), read_concentration(capsule)}}});
  }
  return object;
}

void set_centre(SpecimenObject& object, const Vec3& centre) {
  for (Surface& s : object.surfaces) s.centre_um = centre;
}

// Each object's drift direction, drawn in the focal plane from its name; and
// a capsule that would cut its swollen cell refused.
void check_time_course(const ConfigNode& root, Specimen& specimen) {
  const TimeCourse& course = specimen.time_course;
  for (SpecimenObject& object : specimen.objects) {
    if (course.drift_um_per_s > 0.0) {
      CounterRng rng(combine(hash_text(object.name), hash_text("drift")));
      const double angle = 2.0 * M_PI * rng.uniform();
      object.drift_um_per_s = {course.drift_um_per_s * std::cos(angle),
                               course.drift_um_per_s * std::sin(angle), 0.0};
    }
    if (!course.challenge || object.kind != "chondron") continue;
    const OsmoticChallenge& c = *course.challenge;
    for (const double factor :
         {c.peak_volume_factor(), 1.0 + std::min(0.0, std::min(c.swell, c.regulated))}) {
      const double cell = std::cbrt(factor),
                   capsule = std::cbrt(1.0 + c.capsule_coupling * (factor - 1.0));
      const Surface& outer = object.surfaces[0];
      const Surface& inner = object.surfaces[1];
      for (int i = 0; i < 3; ++i) {
        if ((1.0 - outer.perturbation.amplitude) * outer.semi_axes_um[i] * capsule <=
            inner.semi_axes_um[i] * cell) {
          root.child("osmotic_challenge")
              .fail(fmt::format("swells the cell of {} through its capsule (volume x{:.3f}, "
                                "capsule coupling {}); thicken the capsule "
                                "or lower swell_pct",
                                object.name, factor, c.capsule_coupling));
        }
      }
    }
  }
}

}  // namespace

Specimen load_specimen(const ConfigNode& root, const drivers::DyeLibrary& library,
                       std::uint64_t seed) {
  root.allow_only({"name", "description", "bleaching", "background_photons_per_us", "objects",
                   "osmotic_challenge", "drift_um_per_s", "time_step_s"});
  Specimen specimen;
  specimen.name = root.string("name");
  specimen.description = root.string_or("description", "");
  if (root.has("background_photons_per_us")) {
    specimen.background_photons_per_us = root.number_in("background_photons_per_us", 0.0, 1e6);
  }
  if (auto bleaching = root.optional_child("bleaching")) {
    if (!bleaching->is_map())
      bleaching->fail("must map dye names to bleaching rates per unit dose");
    for (const std::string& key : bleaching->keys()) {
      const ConfigNode name_node = bleaching->child(key);
      const drivers::Dye* dye = library.find(key);
      if (!dye) name_node.fail(fmt::format("names unknown dye '{}'", key));
      specimen.bleach_rate_per_dose[dye->name] = bleaching->number_in(key, 0.0, 100.0);
    }
  }
  specimen.time_course = read_time_course(root);
  const ConfigNode objects = root.child("objects");
  const std::vector<ConfigNode> entries = objects.elements();
  if (entries.empty()) objects.fail("must list at least one object");

  struct Pending {
    SpecimenObject object;
    ConfigNode entry;
    Vec3 region_min, region_max;
    double margin_um;
    std::uint64_t key;
  };
  std::vector<Pending> to_place;
  std::set<std::string> names;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const ConfigNode& entry = entries[e];
    const std::string type = entry.choice("type", {"bead", "ellipsoid", "chondron"});
    if (type == "bead") {
      entry.allow_only({"type", "name", "count", "centre_um", "region_um", "margin_um",
                        "orientation_deg", "diameter_um", "diameter_sd_pct", "dyes", "layers",
                        "concentration"});
    } else if (type == "ellipsoid") {
      entry.allow_only({"type", "name", "count", "centre_um", "region_um", "margin_um",
                        "orientation_deg", "semi_axes_um", "semi_axes_sd_pct", "irregularity",
                        "dyes", "concentration"});
    } else {
      entry.allow_only({"type", "name", "count", "centre_um", "region_um", "margin_um",
                        "orientation_deg", "semi_axes_sd_pct", "cell", "capsule"});
    }
    const std::string base = entry.string_or("name", type);
    if (!names.insert(base).second) {
      const std::string message =
          fmt::format("'{}' is used by two entries; give each a distinct name", base);
      if (entry.has("name")) entry.child("name").fail(message);
      entry.fail(message);
    }
    const long long count = entry.integer_or("count", 1);
    if (count < 1 || count > 1000) entry.child("count").fail("must be between 1 and 1000");
    if (entry.has("centre_um") == entry.has("region_um")) {
      entry.fail("needs exactly one of centre_um (one object) or region_um (seeded placement)");
    }
    if (entry.has("centre_um") && count != 1)
      entry.child("count").fail("must be 1 with centre_um; use region_um to place several");
    for (long long k = 0; k < count; ++k) {
      const std::uint64_t key =
          combine(combine(seed, hash_text(base)), static_cast<std::uint64_t>(k));
      CounterRng rng(key);
      Pending p{build_object(entry, type, library, rng, key), entry, {}, {}, 0.0, key};
      p.object.name = fmt::format("{}-{}", base, k + 1);
      if (auto centre = entry.optional_child("centre_um")) {
        set_centre(p.object, read_vec3(*centre, false));
        specimen.objects.push_back(std::move(p.object));
        continue;
      }
      const ConfigNode region = entry.child("region_um");
      region.allow_only({"min", "max"});
      p.region_min = read_vec3(region.child("min"), false);
      p.region_max = read_vec3(region.child("max"), false);
      for (int i = 0; i < 3; ++i) {
        if (!(p.region_min[i] <= p.region_max[i]))
          region.child("max").fail("must be >= min in every axis");
      }
      p.margin_um = entry.has("margin_um") ? entry.number_in("margin_um", 0.0, 1000.0) : 1.0;
      to_place.push_back(std::move(p));
    }
  }
  // Seeded placement by rejection against bounding spheres, so objects never overlap.
  for (Pending& p : to_place) {
    CounterRng rng(combine(p.key, hash_text("placement")));
    const double radius = p.object.surfaces[0].max_extent_um();
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      Vec3 c;
      for (int i = 0; i < 3; ++i)
        c[i] = p.region_min[i] + rng.uniform() * (p.region_max[i] - p.region_min[i]);
      placed = std::all_of(specimen.objects.begin(), specimen.objects.end(),
                           [&](const SpecimenObject& o) {
                             return norm(o.surfaces[0].centre_um - c) >=
                                    radius + o.surfaces[0].max_extent_um() + p.margin_um;
                           });
      if (placed) set_centre(p.object, c);
    }
    if (!placed) {
      p.entry.child("region_um")
          .fail(fmt::format("has no room for {} without overlap (margin {} µm); enlarge the region "
                            "or lower count",
                            p.object.name, p.margin_um));
    }
    specimen.objects.push_back(std::move(p.object));
  }
  check_time_course(root, specimen);
  return specimen;
}

}  // namespace pinhole::sim
