#include "array_planes.hpp"

#include <cstring>
#include <stdexcept>

namespace pinhole::python {
namespace {

std::string dtype_name(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

// Integer or floating samples as uint16, refused unless every one is a whole
// number the measurer's 16-bit samples can hold (a rounding would move the
// surface, so it is the caller's decision).
py::array as_uint16(const py::array& a, const std::string& what) {
  py::module_ np = py::module_::import("numpy");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f') {
    throw py::value_error(what + ": dtype " + dtype_name(a) +
                          " is not a grey-value type (uint8, uint16, or whole numbers 0..65535 in "
                          "another integer or floating type)");
  }
  if (a.size() > 0) {
    const bool finite = kind != 'f' || np.attr("isfinite")(a).attr("all")().cast<bool>();
    const double lo = np.attr("min")(a).cast<double>();
    const double hi = np.attr("max")(a).cast<double>();
    const bool whole = kind != 'f' || np.attr("array_equal")(a, np.attr("round")(a)).cast<bool>();
    if (!finite || !whole || lo < 0 || hi > 65535) {
      throw py::value_error(what + ": " + dtype_name(a) +
                            " samples must be whole numbers in 0..65535 (the measurer reads 8- and "
                            "16-bit samples); scale and round first, e.g. "
                            "np.round(a * k).astype(np.uint16)");
    }
  }
  return a.attr("astype")(np.attr("uint16"));
}

}  // namespace

ArrayPlanes::ArrayPlanes(const py::array& array, int ndim, const std::string& what) {
  if (array.ndim() != ndim) {
    throw py::value_error(what + ": expected a " + std::to_string(ndim) + "-D array (" +
                          (ndim == 3 ? "z, y, x" : "y, x") + "), got " +
                          std::to_string(array.ndim()) + "-D");
  }
  py::module_ np = py::module_::import("numpy");
  const py::dtype dt = array.dtype();
  const bool native = dt.attr("isnative").cast<bool>();
  if (dt.kind() == 'u' && dt.itemsize() == 1) {
    array_ = array;
    bits_ = 8;
  } else if (dt.kind() == 'u' && dt.itemsize() == 2) {
    array_ = native ? array : py::array(array.attr("astype")(np.attr("uint16")));
    bits_ = 16;
  } else {
    array_ = as_uint16(array, what);
    bits_ = 16;
  }
  const py::ssize_t* shape = array_.shape();
  const py::ssize_t* strides = array_.strides();
  const int off = ndim == 3 ? 0 : -1;
  depth_ = ndim == 3 ? int(shape[0]) : 1;
  height_ = int(shape[1 + off]);
  width_ = int(shape[2 + off]);
  stride_z_ = ndim == 3 ? strides[0] : 0;
  stride_y_ = strides[1 + off];
  stride_x_ = strides[2 + off];
  base_ = static_cast<const std::uint8_t*>(array_.data());
}

bool ArrayPlanes::shared(int) const {
  const std::ptrdiff_t item = bits_ / 8;
  return (stride_x_ == item || width_ == 1) && (stride_y_ >= item * width_ || height_ == 1);
}

processing::SliceView ArrayPlanes::plane(int z, std::vector<std::uint8_t>& scratch) const {
  const std::size_t item = std::size_t(bits_ / 8);
  const std::uint8_t* first = base_ + stride_z_ * z;
  if (shared(z)) {
    const std::size_t row = height_ == 1 ? 0 : std::size_t(stride_y_);
    return {width_, height_, bits_, first, row == item * std::size_t(width_) ? 0 : row};
  }
  scratch.resize(item * std::size_t(width_) * std::size_t(height_));
  std::uint8_t* out = scratch.data();
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = first + stride_y_ * y;
    for (int x = 0; x < width_; ++x, out += item) std::memcpy(out, row + stride_x_ * x, item);
  }
  return {width_, height_, bits_, scratch.data(), 0};
}

}  // namespace pinhole::python
