#include "pinhole/acquisition/daemon/frame_previews.hpp"

#include "pinhole/acquisition/daemon/frame_png.hpp"

namespace pinhole::acquisition::daemon {

FramePreviews::FramePreviews(std::chrono::milliseconds interval, Encoder encoder)
    : interval_(interval), encoder_(encoder ? std::move(encoder) : Encoder(encode_frame_png)) {}

FramePreviews::Preview FramePreviews::get(const std::string& scan, const FramePtr& latest) {
  std::shared_ptr<Channel> channel;
  {
    std::lock_guard lock(mutex_);
    auto& slot = channels_[latest->meta.channel];
    if (!slot) slot = std::make_shared<Channel>();
    channel = slot;
  }
  std::lock_guard lock(channel->encoding);
  if (channel->last.frame && channel->scan == scan &&
      (channel->last.frame == latest ||
       std::chrono::steady_clock::now() - channel->encoded_at < interval_)) {
    return channel->last;
  }
  channel->last = {latest, std::make_shared<const std::string>(encoder_(*latest))};
  channel->scan = scan;
  // From the end of the encoding: however long a frame takes, the channel's
  // encodings take at most their share of a core between one interval and the next.
  channel->encoded_at = std::chrono::steady_clock::now();
  return channel->last;
}

}  // namespace pinhole::acquisition::daemon
