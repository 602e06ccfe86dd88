#include "pinhole/acquisition/daemon/metrics_text.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace pinhole::acquisition::daemon {
namespace {

using ::testing::HasSubstr;

TEST(MetricsText, WritesPrometheusSamplesWithHelpAndType) {
  ServiceCounters c;
  c.scans_by_state = {{JobState::Queued, 2}, {JobState::Done, 5}};
  c.queue_depth = 2;
  c.frames_acquired = 140;
  c.frames_dropped = 0;
  c.device_errors = 1;
  c.scans_in_memory = 7;
  c.scans_evicted = 3;
  c.resident_bytes = 31457280;
  c.heap_in_use_bytes = 1048576;
  c.open_fds = 9;
  c.threads = 70;
  const std::string text = prometheus_text(c, {{200, 10}, {404, 3}}, 12.5);
  EXPECT_THAT(text, HasSubstr("# TYPE pinhole_scans gauge\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_scans{state=\"queued\"} 2\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_scans{state=\"done\"} 5\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_queue_depth 2\n"));
  EXPECT_THAT(text, HasSubstr("# TYPE pinhole_frames_acquired_total counter\npinhole_frames_acquired_total 140\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_frames_dropped_total 0\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_device_errors_total 1\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_http_responses_total{code=\"404\"} 3\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_uptime_seconds 12.5\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_scans_in_memory 7\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_scans_evicted 3\n"));
  EXPECT_THAT(text, HasSubstr("# TYPE process_resident_memory_bytes gauge\nprocess_resident_memory_bytes 31457280\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_heap_in_use_bytes 1048576\n"));
  EXPECT_THAT(text, HasSubstr("process_open_fds 9\n"));
  EXPECT_THAT(text, HasSubstr("pinhole_threads 70\n"));
  // Every line is a comment or "name[{labels}] value" (pinhole_*, and the standard process_*).
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    ASSERT_NE(end, std::string::npos);
    const std::string line = text.substr(start, end - start);
    EXPECT_TRUE(line.rfind("# ", 0) == 0 || line.rfind("pinhole_", 0) == 0 || line.rfind("process_", 0) == 0) << line;
    start = end + 1;
  }
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
