#pragma once
// The latest frame of each channel as a PNG, shared by every client: a frame is
// encoded once, by the first request that wants it, and a channel at most once
// per interval however many clients ask and however fast the scan goes, so
// twenty pages cost the daemon the encodings of one. The encoding runs on the
// asking request's thread, never on the scan's.

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "pinhole/acquisition/engine/frame_sink.hpp"

namespace pinhole::acquisition::daemon {

class FramePreviews {
 public:
  using Encoder = std::function<std::string(const drivers::Frame&)>;
  struct Preview {
    FramePtr frame;  // the frame the PNG shows (its z and grid index go in the reply)
    std::shared_ptr<const std::string> png;
  };

  // encoder: frame_png.hpp's, unless a test counts the calls.
  explicit FramePreviews(std::chrono::milliseconds interval = std::chrono::milliseconds(250),
                         Encoder encoder = nullptr);

  // latest: the newest frame of its channel in scan `scan`. Its PNG, or the
  // channel's last one if that is of the same scan and was encoded less than an
  // interval ago (a newer frame waits for the next interval).
  Preview get(const std::string& scan, const FramePtr& latest);

 private:
  struct Channel {
    std::mutex encoding;  // one encoding per channel at a time; other requests wait and take it
    std::string scan;
    Preview last;
    std::chrono::steady_clock::time_point encoded_at;
  };
  std::chrono::milliseconds interval_;
  Encoder encoder_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Channel>> channels_;  // by channel name
};

}  // namespace pinhole::acquisition::daemon
