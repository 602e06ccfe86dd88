#pragma once
// Analytic phantoms: objects bounded by (optionally irregular) ellipsoids and
// split into dye-filled compartments, read from config/specimens/*.yaml.
//
// Coordinates are the image frame in true (physical) µm: pixel (i, j) of a
// full-field frame is centred at x = i * pixel_um, y = j * pixel_um; z is the
// true depth on the stage's scale (equal to the stage position when the sample
// and immersion indices match; see optics.hpp for the mismatched case).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/dye.hpp"
#include "pinhole/sim/geometry.hpp"
#include "pinhole/sim/time_course.hpp"

namespace pinhole::sim {

// A smooth random radial perturbation of the unit sphere: factor(u) = 1 + amplitude * f(u)
// with |f| <= 1, f a sum of a few low-frequency plane waves restricted to the sphere.
struct RadialPerturbation {
  double amplitude = 0.0;
  struct Wave {
    Vec3 direction;  // wave vector (frequency in radians per unit-sphere length)
    double phase;
    double weight;  // weights sum to 1
  };
  std::vector<Wave> waves;
  double factor(const Vec3& unit_direction) const;
  static RadialPerturbation random(double amplitude, std::uint64_t key);
};

// A closed surface: the ellipsoid {c + R diag(a) (k(u) r u) : r <= 1} with k the perturbation.
struct Surface {
  Vec3 centre_um{};
  Mat3 rotation = identity();  // columns: the semi-axes' directions
  Vec3 semi_axes_um{1, 1, 1};
  RadialPerturbation perturbation;
  // Perturbation factor along the direction of p (1 without perturbation).
  double scale_at(const Vec3& p_um) const;
  double max_extent_um() const;
};

struct DyeAmount {
  std::string dye;  // canonical name from the dye library
  double concentration = 1.0;
};

// The region inside `outer` and outside `inner` (-1: none), filled with `dyes`.
struct Compartment {
  std::string name;
  int outer = 0;
  int inner = -1;
  std::vector<DyeAmount> dyes;
};

struct SpecimenObject {
  std::string name;               // e.g. "bead-1"
  std::string kind;               // bead, ellipsoid, chondron
  std::string union_name;         // compartment name of the whole object: "whole", "chondron"
  std::vector<Surface> surfaces;  // surfaces[0] bounds the whole object
  std::vector<Compartment> compartments;
  Vec3 drift_um_per_s{};  // its centre moves by this each second (TimeCourse::drift_um_per_s)
};

struct Specimen {
  std::string name;
  std::string description;
  std::vector<SpecimenObject> objects;
  // Photobleaching rate per unit dose, by dye; dose of one frame =
  // laser power fraction * excitation efficiency at the line * pixel dwell (µs).
  std::map<std::string, double> bleach_rate_per_dose;
  // Uniform autofluorescence / stray light, photons per µs of dwell at full power.
  double background_photons_per_us = 0.0;
  // How it changes with the simulator's clock (time_course.hpp); nothing by default.
  TimeCourse time_course;

  // Dyes used anywhere, canonical names.
  std::vector<std::string> dyes() const;
};

// Reads a specimen file. `seed` drives per-object draws (bead diameter spread,
// placement, orientation, irregularity); dyes are checked against `dyes`.
Specimen load_specimen(const drivers::ConfigNode& root, const drivers::DyeLibrary& dyes,
                       std::uint64_t seed);

// The specimen at time t (time_course.hpp): cells scaled about their centres,
// every object moved by its drift.
Specimen posed_at(const Specimen& specimen, double t_s);

}  // namespace pinhole::sim
