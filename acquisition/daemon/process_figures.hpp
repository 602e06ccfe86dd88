#pragma once
// The daemon's own resources, for its metrics.

#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

// Resident memory, heap in use, fds and threads of this process, into `c`.
void process_figures(ServiceCounters& c);

}  // namespace pinhole::acquisition::daemon
