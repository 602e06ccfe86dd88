#include "pinhole/acquisition/daemon/metrics_text.hpp"

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

namespace {
void metric(std::string& out, const char* name, const char* type, const char* help, const std::string& samples) {
  out += fmt::format("# HELP {} {}\n# TYPE {} {}\n{}", name, help, name, type, samples);
}
std::string sample(const char* name, double value) { return fmt::format("{} {}\n", name, value); }
}  // namespace

std::string prometheus_text(const ServiceCounters& c, const ResponseCounts& responses, double uptime_s) {
  std::string out;
  metric(out, "pinhole_up", "gauge", "1 while pinholed serves requests.", sample("pinhole_up", 1));
  metric(out, "pinhole_uptime_seconds", "gauge", "Seconds since pinholed started.",
         sample("pinhole_uptime_seconds", uptime_s));
  std::string by_state;
  for (const auto& [state, n] : c.scans_by_state) by_state += fmt::format("pinhole_scans{{state=\"{}\"}} {}\n", to_string(state), n);
  metric(out, "pinhole_scans", "gauge", "Scans known to the daemon, by state.", by_state);
  metric(out, "pinhole_scans_in_memory", "gauge", "Scans held in memory: queued, running and the listed history.",
         sample("pinhole_scans_in_memory", c.scans_in_memory));
  metric(out, "pinhole_scans_evicted", "gauge", "Ended scans past --history: on disk, no longer listed.",
         sample("pinhole_scans_evicted", c.scans_evicted));
  metric(out, "pinhole_scans_submitted_total", "counter", "Scans accepted since start.",
         sample("pinhole_scans_submitted_total", static_cast<double>(c.scans_submitted)));
  metric(out, "pinhole_queue_depth", "gauge", "Scans waiting to run.", sample("pinhole_queue_depth", c.queue_depth));
  metric(out, "pinhole_frames_acquired_total", "counter", "Frames acquired since start.",
         sample("pinhole_frames_acquired_total", static_cast<double>(c.frames_acquired)));
  metric(out, "pinhole_frames_dropped_total", "counter", "Frames a sink dropped, over finished scans.",
         sample("pinhole_frames_dropped_total", static_cast<double>(c.frames_dropped)));
  metric(out, "pinhole_sink_waits_total", "counter", "Times the frame bus waited for a full sink queue.",
         sample("pinhole_sink_waits_total", static_cast<double>(c.sink_waits)));
  metric(out, "pinhole_grab_retries_total", "counter", "Detector grabs retried after a device error.",
         sample("pinhole_grab_retries_total", static_cast<double>(c.grab_retries)));
  metric(out, "pinhole_device_errors_total", "counter", "Scans ended by a device or acquisition error.",
         sample("pinhole_device_errors_total", static_cast<double>(c.device_errors)));
  metric(out, "pinhole_event_followers", "gauge", "Clients following a scan's event stream.",
         sample("pinhole_event_followers", c.event_followers));
  metric(out, "process_resident_memory_bytes", "gauge", "Resident memory of pinholed.",
         sample("process_resident_memory_bytes", static_cast<double>(c.resident_bytes)));
  metric(out, "pinhole_heap_in_use_bytes", "gauge", "Heap allocated and not freed (glibc mallinfo2).",
         sample("pinhole_heap_in_use_bytes", static_cast<double>(c.heap_in_use_bytes)));
  metric(out, "process_open_fds", "gauge", "Open file descriptors.", sample("process_open_fds", c.open_fds));
  metric(out, "pinhole_threads", "gauge", "Threads of pinholed.", sample("pinhole_threads", c.threads));
  std::string by_code;
  for (const auto& [code, n] : responses) by_code += fmt::format("pinhole_http_responses_total{{code=\"{}\"}} {}\n", code, n);
  metric(out, "pinhole_http_responses_total", "counter", "HTTP responses sent, by status code.", by_code);
  return out;
}

}  // namespace pinhole::acquisition::daemon
