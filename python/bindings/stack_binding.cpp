// pinhole.read_stack(path): a z-stack file through the product's own reader
// (OME-TIFF, ImageJ TIFF, plain multi-page TIFF), its pixels as one NumPy
// array and its OME metadata beside them, as `pinhole measure` reads it.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::python {
namespace {

using acquisition::StackInfo;

struct Stack {
  StackInfo info;
  py::array data;  // (c, z, y, x)

  // `pinhole measure --channel`'s rule: a name, else a 0-based index.
  int channel_index(const py::object& channel) const {
    if (channel.is_none()) return 0;
    if (py::isinstance<py::str>(channel)) {
      const std::string name = channel.cast<std::string>();
      for (int c = 0; c < info.size_c; ++c)
        if (info.channel_names[std::size_t(c)] == name) return c;
    } else if (py::isinstance<py::int_>(channel)) {
      const int c = channel.cast<int>();
      if (c >= 0 && c < info.size_c) return c;
    }
    std::string names;
    for (int c = 0; c < info.size_c; ++c)
      names += (c ? ", " : "") + std::to_string(c) + "=" + info.channel_names[std::size_t(c)];
    throw py::value_error("channel " + py::str(channel).cast<std::string>() +
                          ": no such channel (the stack has " + names + ")");
  }

  // Each plane's z as pinhole measure takes it: the file's position, else
  // the plane index times the voxel depth.
  py::array_t<double> z_um(const py::object& channel) const {
    const int c = channel_index(channel);
    py::array_t<double> z(info.size_z);
    auto out = z.mutable_unchecked<1>();
    for (int k = 0; k < info.size_z; ++k) {
      const std::optional<double> p = info.plane_position_z_um(c, k);
      if (!p && !info.voxel_um.z) {
        throw py::value_error(
            info.path.string() +
            ": the file gives neither plane positions nor the voxel depth; pass z_um");
      }
      out(k) = p ? *p : k * *info.voxel_um.z;
    }
    return z;
  }
};

py::object optional_number(const std::optional<double>& v) {
  return v ? py::object(py::float_(*v)) : py::none();
}

py::dict optics_dict(const acquisition::ChannelOptics& o) {
  py::dict d;
  d["lens_na"] = optional_number(o.lens_na);
  d["magnification"] = optional_number(o.magnification);
  d["immersion"] = o.immersion;
  d["refractive_index"] = optional_number(o.refractive_index);
  d["excitation_nm"] = optional_number(o.excitation_nm);
  d["emission_nm"] = optional_number(o.emission_nm);
  d["pinhole_diameter_um"] = optional_number(o.pinhole_diameter_um);
  d["acquisition_mode"] = o.acquisition_mode;
  d["unreadable"] = o.unreadable;
  return d;
}

Stack read_stack(const std::filesystem::path& path) {
  std::optional<acquisition::StackReader> reader;
  {
    py::gil_scoped_release release;
    reader.emplace(path);
  }
  Stack stack{reader->info(), py::array()};
  const StackInfo& info = stack.info;
  const std::vector<py::ssize_t> shape{info.size_c, info.size_z, py::ssize_t(info.size_y),
                                       py::ssize_t(info.size_x)};
  const bool wide = info.format == drivers::PixelFormat::Mono16;
  stack.data = wide ? py::array(py::array_t<std::uint16_t>(shape))
                    : py::array(py::array_t<std::uint8_t>(shape));
  auto* out = static_cast<std::uint8_t*>(stack.data.mutable_data());
  const std::size_t plane_bytes = std::size_t(info.size_x) * info.size_y * (wide ? 2 : 1);
  {
    py::gil_scoped_release release;
    for (int c = 0; c < info.size_c; ++c) {
      for (int z = 0; z < info.size_z; ++z, out += plane_bytes) {
        const drivers::Frame plane = reader->read_plane(c, z);
        if (plane.pixels.size() != plane_bytes) {
          throw acquisition::TiffError(path, "plane " + std::to_string(z) + " of channel " +
                                                 std::to_string(c) +
                                                 " is not the size the file declares");
        }
        std::memcpy(out, plane.pixels.data(), plane_bytes);
      }
    }
  }
  return stack;
}

}  // namespace

void bind_stack(py::module_& module) {
  using namespace pybind11::literals;
  py::register_exception<acquisition::TiffError>(module, "StackError", PyExc_OSError);

  py::class_<Stack>(module, "Stack", "A z-stack read by pinhole.read_stack().")
      .def_property_readonly("path", [](const Stack& s) { return s.info.path; })
      .def_property_readonly(
          "kind", [](const Stack& s) { return std::string(acquisition::to_string(s.info.kind)); },
          "'OME-TIFF', 'ImageJ TIFF' or 'plain TIFF'")
      .def_readonly("data", &Stack::data, "the pixels, (c, z, y, x) uint8 or uint16")
      .def_property_readonly(
          "channel_names", [](const Stack& s) { return s.info.channel_names; },
          "one per channel; '' where the file names none")
      .def_property_readonly(
          "voxel_um",
          [](const Stack& s) {
            const auto& v = s.info.voxel_um;
            return py::make_tuple(optional_number(v.x), optional_number(v.y), optional_number(v.z));
          },
          "(x, y, z) in um, None for an axis the file does not give in physical units")
      .def_property_readonly("bigtiff", [](const Stack& s) { return s.info.bigtiff; })
      .def_property_readonly(
          "marked_incomplete", [](const Stack& s) { return s.info.marked_incomplete; },
          "pinhole's annotation says the scan stopped before the stack was complete")
      .def_property_readonly(
          "recorded_settings",
          [](const Stack& s) {
            py::list out;
            for (const auto& kv : s.info.recorded_measurement) {
              if (!kv) {
                out.append(py::none());
                continue;
              }
              py::dict d;
              for (const auto& [k, v] : *kv) d[py::str(k)] = v;
              out.append(d);
            }
            return out;
          },
          "per channel: the measurement settings pinhole recorded as text key/values (None: none)")
      .def_property_readonly(
          "optics",
          [](const Stack& s) {
            py::list out;
            for (const auto& o : s.info.optics) out.append(optics_dict(o));
            return out;
          },
          "per channel (OME-TIFF): the objective and channel optics the file states")
      .def("channel_index", &Stack::channel_index, "channel"_a = py::none(),
           "A channel name or 0-based index as its index (ValueError naming the channels).")
      .def(
          "channel",
          [](const Stack& s, const py::object& c) { return s.data[py::int_(s.channel_index(c))]; },
          "channel"_a = py::none(), "One channel's (z, y, x) planes, a view of data.")
      .def("z_um", &Stack::z_um, "channel"_a = py::none(),
           "Each plane's z in um: the file's stage position, else the index times the voxel depth.")
      .def("__repr__", [](const Stack& s) {
        return "pinhole.Stack(" + s.info.path.string() + ", " +
               std::string(acquisition::to_string(s.info.kind)) + ", " +
               std::to_string(s.info.size_c) + "x" + std::to_string(s.info.size_z) + "x" +
               std::to_string(s.info.size_y) + "x" + std::to_string(s.info.size_x) + ")";
      });

  module.def(
      "read_stack", &read_stack, "path"_a,
      "Read a z-stack (OME-TIFF, ImageJ TIFF or plain multi-page TIFF) with pinhole's own reader.\n"
      "Raises pinhole.StackError (an OSError) with the message `pinhole measure` prints.");
}

}  // namespace pinhole::python
