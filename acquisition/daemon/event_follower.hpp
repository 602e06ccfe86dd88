#pragma once
// GET scans/{id}/events: the scan's current state first, then its events as
// they happen, as server-sent events, until the scan ends or the client leaves.
// A follower holds no thread while it waits: the server asks it for more when
// the scan's event stream wakes it, or once a second for a keep-alive comment.

#include <atomic>
#include <memory>
#include <string>

#include "http_exchange.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

// Throws ApiError(404) for an unknown scan, before any header is sent.
void follow_events(HttpResponse& res, ScanService& service, const std::string& id,
                   const std::atomic<bool>& stopping);

}  // namespace pinhole::acquisition::daemon
