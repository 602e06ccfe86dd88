#pragma once
// The /api/v1 routes.

#include <atomic>
#include <chrono>
#include <functional>

#include "http_router.hpp"
#include "pinhole/acquisition/daemon/metrics_text.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

struct ApiContext {
  ScanService& service;
  const std::atomic<bool>& stopping;            // event streams end when set
  std::function<ResponseCounts()> response_counts;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

// Registers every route; a path that exists answers other methods with 405.
void install_api_routes(HttpRouter& router, ApiContext& context);

}  // namespace pinhole::acquisition::daemon
