#pragma once
// GET scans/{id}/events: the scan's current state first, then its events as
// they happen, as server-sent events, until the scan ends or the client leaves.

#include <atomic>
#include <string>

#include <httplib.h>

#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

// Throws ApiError(404) for an unknown scan, before any header is sent.
void follow_events(httplib::Response& res, ScanService& service, const std::string& id,
                   const std::atomic<bool>& stopping);

}  // namespace pinhole::acquisition::daemon
