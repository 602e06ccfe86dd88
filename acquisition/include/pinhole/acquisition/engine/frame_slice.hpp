#pragma once
// A detector frame as the measurer's slice: the same pixels, not copied.

#include "pinhole/drivers/frame.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::acquisition {

inline processing::SliceView slice_view_of(const drivers::Frame& frame) {
  processing::SliceView view;
  view.width = static_cast<int>(frame.width);
  view.height = static_cast<int>(frame.height);
  view.bits = frame.format == drivers::PixelFormat::Mono16 ? 16 : 8;
  view.data = frame.pixels.data();
  return view;
}

}  // namespace pinhole::acquisition
