#pragma once
// Input a command refuses (kExitBadInput): its message says where and what.

#include <stdexcept>

namespace pinhole::cli {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pinhole::cli
