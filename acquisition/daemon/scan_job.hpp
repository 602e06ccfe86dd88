#pragma once
// The scan service's record of one scan (private to the service's files).

#include <memory>
#include <optional>

#include "pinhole/acquisition/daemon/event_stream.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

// A queued or running scan in full; once ended (retire()), only its summary:
// no plan, no events, no control.
struct ScanService::Job {
  ScanStatus status;
  std::optional<ScanPlan> plan;  // absent for scans that will not run again
  std::shared_ptr<EventStream> events = std::make_shared<EventStream>();
  std::shared_ptr<ScanControl> control = std::make_shared<ScanControl>();
  bool cancel_requested = false;  // by a client, as opposed to the daemon stopping
};

}  // namespace pinhole::acquisition::daemon
