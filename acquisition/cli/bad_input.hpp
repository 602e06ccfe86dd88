#pragma once
// Refused input of a command: its message is printed as it is, and the
// command exits with kExitBadInput.

#include <stdexcept>

namespace pinhole::cli {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pinhole::cli
