#pragma once

// The 1998 report's local operators (mean, median, maximum = dilation,
// minimum = erosion, opening, closing; Klette and Zamperoni), applied to one
// slice at a time as the report did, over a square size x size window, on 8-
// and 16-bit slices, through OpenCV. They run before a slice is measured (a
// slice filter of `pinhole measure --local-operator` and of a plan's
// `measure: {local_operator: ...}`), ahead of the measurer's own prefilter.
//
// Border: the edge pixels are repeated outwards (OpenCV's BORDER_REPLICATE),
// for all six, because OpenCV's median offers no other. For the four
// morphological operators that is the window clipped to the image: repeated
// values never raise a maximum nor lower a minimum. An object cut by the
// image's edge is neither grown nor shrunk there, as a constant (background)
// border would shrink it under erosion and opening.

#include <ostream>
#include <string>
#include <string_view>

#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

enum class LocalOperatorKind {
  Mean,     // the window's average, rounded to the nearest grey value
  Median,   // the window's middle value
  Maximum,  // grey dilation with the square
  Minimum,  // grey erosion with the square
  Opening,  // minimum, then maximum: removes bright specks smaller than the window
  Closing,  // maximum, then minimum: fills dark specks smaller than the window
};

inline constexpr int kMinLocalOperatorSize = 3;
inline constexpr int kMaxLocalOperatorSize = 15;

struct LocalOperator {
  LocalOperatorKind kind = LocalOperatorKind::Median;
  int size = 3;  // odd, kMinLocalOperatorSize..kMaxLocalOperatorSize: a size x size window
  bool operator==(const LocalOperator&) const = default;
};

std::string_view to_string(LocalOperatorKind kind);
std::string to_string(const LocalOperator& op);  // "median:3"
std::ostream& operator<<(std::ostream& os, const LocalOperator& op);

// "NAME" (size 3) or "NAME:SIZE"; NAME is mean, median, maximum (or
// dilation), minimum (or erosion), opening or closing. Throws
// std::invalid_argument saying what is wrong (an unknown name, an even or
// out-of-range size).
LocalOperator parse_local_operator(std::string_view text);

// Writes op applied to `slice` into dst: width x height pixels of
// slice.bits bits, tightly packed, not overlapping the slice. Throws
// std::invalid_argument on an unusable slice or operator.
void apply_local_operator(const LocalOperator& op, const SliceView& slice, void* dst);

}  // namespace pinhole::processing
