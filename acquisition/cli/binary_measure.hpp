#pragma once
// `pinhole measure --method binary-crofton | binary-faces`: a binary
// (segmented) stack measured by the binary measurer instead of marching cubes.

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/binary_area.hpp"

namespace pinhole::cli {

// The --method names that select the binary measurer, and their rules.
std::optional<processing::BinaryAreaMethod> binary_method(std::string_view method);

struct BinaryMeasureOptions {
  processing::BinaryAreaMethod method = processing::BinaryAreaMethod::Crofton;
  // A voxel is in when >= level. Empty: in when nonzero, and the stack must
  // be a mask (at most two values, one of them 0).
  std::optional<double> level;
  std::array<double, 3> voxel_um{};  // z after the axial scale
  double min_object_um3 = 0;
  bool json = false;
};

// Measures channel `channel` of the stack and prints the objects. Throws
// std::invalid_argument, saying which plane and value, for a stack that is
// not a mask when no level is given.
int measure_binary(acquisition::StackReader& reader, int channel,
                   const BinaryMeasureOptions& options);

}  // namespace pinhole::cli
