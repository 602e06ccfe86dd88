#pragma once
// A NumPy array of z-planes (z, y, x) as the measurer's slices: each plane a
// view of the array's own memory where its rows lie as the measurer reads
// them (x contiguous), else a packed copy of that plane alone.

#include <pybind11/numpy.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pinhole/processing/slice.hpp"

namespace pinhole::python {

namespace py = pybind11;

class ArrayPlanes {
 public:
  // uint8 and uint16 are read as they are; other integer and floating types
  // are converted to uint16 when every sample is a whole number in 0..65535,
  // else refused (ValueError naming `what`). ndim must be `ndim` (3 for a
  // stack, 2 for one slice, read as a stack of one plane).
  ArrayPlanes(const py::array& array, int ndim, const std::string& what);

  int depth() const { return depth_; }
  int height() const { return height_; }
  int width() const { return width_; }
  int bits() const { return bits_; }

  // Plane z as it lies in the array, when its rows are x-contiguous and in
  // ascending order (shared() true); else packed into scratch. Reads memory
  // only: callable without the GIL while this object lives.
  processing::SliceView plane(int z, std::vector<std::uint8_t>& scratch) const;
  bool shared(int z) const;

 private:
  py::array array_;  // keeps the memory (the caller's, or the converted copy)
  const std::uint8_t* base_ = nullptr;
  int depth_ = 0, height_ = 0, width_ = 0, bits_ = 8;
  std::ptrdiff_t stride_z_ = 0, stride_y_ = 0, stride_x_ = 0;
};

}  // namespace pinhole::python
