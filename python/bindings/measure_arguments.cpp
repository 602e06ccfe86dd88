#include "measure_arguments.hpp"

#include <cmath>

namespace pinhole::python {
namespace {

std::string repr(const py::object& value) {
  return py::repr(value).cast<std::string>();
}

template <typename T>
T known(std::optional<T> parsed, const std::string& keyword, const std::string& text,
        const char* names) {
  if (!parsed) throw py::value_error(keyword + "='" + text + "': not a known name (" + names + ")");
  return *parsed;
}

}  // namespace

std::array<double, 3> triple(const py::object& value, const std::string& keyword, bool allow_zero) {
  std::array<double, 3> v{};
  bool ok =
      py::isinstance<py::sequence>(value) && !py::isinstance<py::str>(value) && py::len(value) == 3;
  if (ok) {
    try {
      for (std::size_t i = 0; i < 3; ++i) v[i] = value.cast<py::sequence>()[i].cast<double>();
    } catch (const py::cast_error&) {
      ok = false;
    }
  }
  for (double x : v) ok = ok && std::isfinite(x) && (allow_zero ? x >= 0 : x > 0);
  if (!ok) {
    throw py::value_error(keyword + "=" + repr(value) + ": expected three " +
                          (allow_zero ? "non-negative" : "positive") + " numbers X,Y,Z in um");
  }
  return v;
}

MeasureArguments measure_arguments(const py::object& iso, const std::string& prefilter,
                                   const py::object& blur_sigma_um,
                                   const py::object& gaussian_sigma_um, const std::string& vertices,
                                   const std::string& ambiguity, double min_object_um3,
                                   double axial_scale, int auto_iso_stride, int threads,
                                   bool keep_mesh) {
  MeasureArguments out;
  processing::MeasureSettings& s = out.settings;
  if (py::isinstance<py::str>(iso)) {
    if (iso.cast<std::string>() != "auto")
      throw py::value_error("iso=" + repr(iso) + ": expected 'auto' or a number");
  } else {
    double level = NAN;
    try {
      level = iso.cast<double>();
    } catch (const py::cast_error&) {
    }
    if (!std::isfinite(level))
      throw py::value_error("iso=" + repr(iso) + ": expected 'auto' or a number");
    s.iso = level;
  }
  s.prefilter = known(processing::parse_prefilter(prefilter), "prefilter", prefilter,
                      "none, median-2d, median-3d, gaussian-3d");
  s.vertices =
      known(processing::parse_vertex_mode(vertices), "vertices", vertices, "exact, midpoint");
  s.ambiguity = known(processing::parse_ambiguity_mode(ambiguity), "ambiguity", ambiguity,
                      "asymptotic, larger-volume, smaller-volume");
  if (!gaussian_sigma_um.is_none())
    s.gaussian_sigma_um = triple(gaussian_sigma_um, "gaussian_sigma_um", false);
  if (blur_sigma_um.is_none()) {
    out.blur = BlurChoice::Given;
  } else if (py::isinstance<py::str>(blur_sigma_um)) {
    const std::string text = blur_sigma_um.cast<std::string>();
    if (text == "auto")
      out.blur = BlurChoice::Auto;
    else if (text == "estimate")
      out.blur = BlurChoice::Estimate;
    else if (text != "none")
      throw py::value_error("blur_sigma_um='" + text +
                            "': expected (x, y, z) in um, 'none', 'auto' or 'estimate'");
  } else {
    s.blur_sigma_um = triple(blur_sigma_um, "blur_sigma_um", true);
  }
  if (!std::isfinite(min_object_um3) || min_object_um3 < 0)
    throw py::value_error("min_object_um3=" + std::to_string(min_object_um3) +
                          ": expected a number >= 0");
  if (!std::isfinite(axial_scale) || axial_scale <= 0)
    throw py::value_error("axial_scale=" + std::to_string(axial_scale) + ": expected a number > 0");
  if (auto_iso_stride < 1)
    throw py::value_error("auto_iso_stride=" + std::to_string(auto_iso_stride) +
                          ": expected a whole number >= 1");
  if (threads < 1 || threads > 64)
    throw py::value_error("threads=" + std::to_string(threads) +
                          ": expected a whole number in 1..64");
  s.min_object_um3 = min_object_um3;
  s.axial_scale = axial_scale;
  s.auto_iso_stride = auto_iso_stride;
  s.threads = threads;
  s.keep_mesh = keep_mesh;
  return out;
}

py::dict settings_dict(const processing::MeasureSettings& s, double iso_used) {
  py::dict d;
  d["iso"] = iso_used;
  d["iso_mode"] = s.iso ? "value" : "auto";
  d["method"] = "marching-cubes";
  d["vertices"] = std::string(processing::to_string(s.vertices));
  d["ambiguity"] = std::string(processing::to_string(s.ambiguity));
  d["prefilter"] = std::string(processing::to_string(s.prefilter));
  d["gaussian_sigma_um"] =
      py::make_tuple(s.gaussian_sigma_um[0], s.gaussian_sigma_um[1], s.gaussian_sigma_um[2]);
  if (s.blur_sigma_um) {
    const auto& b = *s.blur_sigma_um;
    d["blur_sigma_um"] = py::make_tuple(b[0], b[1], b[2]);
  } else {
    d["blur_sigma_um"] = py::none();
  }
  d["axial_scale"] = s.axial_scale;
  d["min_object_um3"] = s.min_object_um3;
  d["auto_iso_stride"] = s.auto_iso_stride;
  d["threads"] = s.threads;
  return d;
}

}  // namespace pinhole::python
