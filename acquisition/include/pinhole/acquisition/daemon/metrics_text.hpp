#pragma once
// GET /api/v1/metrics in the Prometheus text exposition format (version 0.0.4).

#include <cstdint>
#include <map>
#include <string>

#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

// HTTP responses sent, by status code.
using ResponseCounts = std::map<int, std::uint64_t>;

std::string prometheus_text(const ServiceCounters& scans, const ResponseCounts& responses, double uptime_s);

}  // namespace pinhole::acquisition::daemon
