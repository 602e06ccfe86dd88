#pragma once

// The measurer's one way of refusing its input: std::invalid_argument with
// the parts, after "StreamingMeasurer: ".

#include <sstream>
#include <stdexcept>

namespace pinhole::processing::mc {

template <class... Args>
[[noreturn]] void bad_input(const Args&... parts) {
  std::ostringstream os;
  os << "StreamingMeasurer: ";
  (os << ... << parts);
  throw std::invalid_argument(os.str());
}

}  // namespace pinhole::processing::mc
