#include "pinhole/acquisition/storage/crash_point.hpp"

#include <signal.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace pinhole::acquisition {

void crash_point(const char* name) {
  static const std::string chosen = [] {
    const char* at = std::getenv("PINHOLE_CRASH_AT");
    return std::string(at ? at : "");
  }();
  if (!chosen.empty() && chosen == name) ::raise(SIGKILL);
}

}  // namespace pinhole::acquisition
