#include "result_binding.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>
#include <vector>

namespace pinhole::python {
namespace {

// A vector's memory handed to NumPy: the array frees it.
template <typename T>
py::array owned_array(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* held = new std::vector<T>(std::move(values));
  py::capsule free_when_done(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, held->data(), free_when_done);
}

template <typename Element, std::size_t N>
std::vector<Element> flattened(const std::vector<std::array<Element, N>>& rows) {
  std::vector<Element> flat;
  flat.reserve(rows.size() * N);
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  return flat;
}

py::tuple xyz(const std::array<double, 3>& v) {
  return py::make_tuple(v[0], v[1], v[2]);
}

std::string object_repr(const processing::ObjectMeasurement& o) {
  std::ostringstream out;
  out.precision(6);
  out << "pinhole.Object(id=" << o.id << ", volume_um3=" << o.volume_um3
      << ", area_um2=" << o.area_um2 << ", sphericity=" << o.sphericity
      << (o.touches_border ? ", touches_border=True" : "") << ")";
  return out.str();
}

}  // namespace

Mesh mesh_arrays(processing::SurfaceMesh&& mesh) {
  const auto n = py::ssize_t(mesh.vertices.size());
  const auto m = py::ssize_t(mesh.triangles.size());
  Mesh out;
  out.vertices = owned_array(flattened(mesh.vertices), {n, 3});
  out.faces = owned_array(flattened(mesh.triangles), {m, 3});
  out.object_ids = owned_array(std::move(mesh.triangle_object), {m});
  return out;
}

void bind_results(py::module_& module) {
  using processing::ObjectMeasurement;
  py::class_<ObjectMeasurement>(module, "Object",
                                "One connected object; everything in micrometres.")
      .def_readonly("id", &ObjectMeasurement::id,
                    "1-based, ordered by (min z, min y, min x) of the object's first voxel")
      .def_readonly("volume_um3", &ObjectMeasurement::volume_um3,
                    "material: outer shell minus cavities")
      .def_readonly("enclosed_volume_um3", &ObjectMeasurement::enclosed_volume_um3,
                    "cavities filled: what the outer shell encloses")
      .def_readonly("area_um2", &ObjectMeasurement::area_um2, "area of the outer shell")
      .def_property_readonly(
          "centroid_um", [](const ObjectMeasurement& o) { return xyz(o.centroid_um); },
          "(x, y, z) of the enclosed solid")
      .def_property_readonly(
          "bbox_um",
          [](const ObjectMeasurement& o) {
            return py::make_tuple(xyz(o.bbox_min_um), xyz(o.bbox_max_um));
          },
          "((x, y, z) min, (x, y, z) max) of the surface")
      .def_readonly("voxels", &ObjectMeasurement::voxels, "voxels with value >= iso")
      .def_readonly("sphericity", &ObjectMeasurement::sphericity,
                    "pi^(1/3) (6 V_enclosed)^(2/3) / A; 1 for a ball")
      .def_readonly("touches_border", &ObjectMeasurement::touches_border,
                    "reaches the edge of the stack")
      .def_readonly("closed", &ObjectMeasurement::closed,
                    "False while a slab next to one of its slices is still unmeasured")
      .def_readonly("iso", &ObjectMeasurement::iso, "the level its numbers are for")
      .def_readonly("volume_correction_um3", &ObjectMeasurement::volume_correction_um3,
                    "blur-bias correction already in volume_um3")
      .def_readonly("area_correction_um2", &ObjectMeasurement::area_correction_um2,
                    "blur-bias correction already in area_um2")
      .def_readonly("below_resolution", &ObjectMeasurement::below_resolution,
                    "thinner than the blur resolves: listed uncorrected")
      .def("__repr__", &object_repr);

  py::class_<Mesh>(
      module, "Mesh",
      "The measured iso-surface as a welded triangle mesh (x, y, z in um); for trimesh:\n"
      "trimesh.Trimesh(m.vertices, m.faces), for napari (z, y, x): "
      "viewer.add_surface((m.vertices[:, ::-1], m.faces))")
      .def_readonly("vertices", &Mesh::vertices,
                    "(n, 3) float32: x, y, z in um (z after axial_scale)")
      .def_readonly("faces", &Mesh::faces, "(m, 3) uint32: counter-clockwise seen from outside")
      .def_readonly("object_ids", &Mesh::object_ids,
                    "(m,) int32: each face's Object.id (0: not listed)")
      .def("__repr__", [](const Mesh& m) {
        return "pinhole.Mesh(" + std::to_string(m.vertices.shape(0)) + " vertices, " +
               std::to_string(m.faces.shape(0)) + " faces)";
      });

  using processing::MeasurementResult;
  py::class_<Measurement>(module, "Measurement",
                          "The objects of one stack and how they were measured.")
      .def_property_readonly(
          "objects", [](const Measurement& m) { return m.result.objects; },
          "the listed objects (volume >= min_object_um3), by id")
      .def_property_readonly(
          "small_objects", [](const Measurement& m) { return m.result.small_objects; },
          "objects smaller than min_object_um3: counted, not listed")
      .def_property_readonly(
          "iso", [](const Measurement& m) { return m.result.iso; }, "the level used")
      .def_property_readonly(
          "iso_resolved", [](const Measurement& m) { return m.result.iso_resolved; },
          "False while an auto iso still waits for slices")
      .def_property_readonly("contrast_interior",
                             [](const Measurement& m) { return m.result.contrast_interior; })
      .def_property_readonly("contrast_steps",
                             [](const Measurement& m) { return m.result.contrast_steps; })
      .def_property_readonly("slices_received",
                             [](const Measurement& m) { return m.result.slices_received; })
      .def_property_readonly("slabs_measured",
                             [](const Measurement& m) { return m.result.slabs_measured; })
      .def_property_readonly("slabs_total",
                             [](const Measurement& m) { return m.result.slabs_total; })
      .def_property_readonly("final", [](const Measurement& m) { return m.result.final; })
      .def_property_readonly("data_min", [](const Measurement& m) { return m.result.data_min; })
      .def_property_readonly("data_max", [](const Measurement& m) { return m.result.data_max; })
      .def_property_readonly("warnings", [](const Measurement& m) { return m.result.warnings; })
      .def_readonly("settings", &Measurement::settings,
                    "the settings used, as `pinhole measure --json` reports them")
      .def_readonly("psf", &Measurement::psf, "where blur_sigma_um came from: {'source': ...}")
      .def_readonly("mesh", &Measurement::mesh,
                    "the surface (pinhole.Mesh) when asked with mesh=True, else None")
      .def("__len__", [](const Measurement& m) { return m.result.objects.size(); })
      .def("__getitem__",
           [](const Measurement& m, py::ssize_t i) {
             const auto n = py::ssize_t(m.result.objects.size());
             if (i < 0) i += n;
             if (i < 0 || i >= n) throw py::index_error("object index out of range");
             return m.result.objects[std::size_t(i)];
           })
      .def("__repr__", [](const Measurement& m) {
        std::ostringstream out;
        out << "pinhole.Measurement(" << m.result.objects.size() << " objects, iso=" << m.result.iso
            << (m.result.final ? "" : ", not final") << ")";
        return out.str();
      });
}

}  // namespace pinhole::python
