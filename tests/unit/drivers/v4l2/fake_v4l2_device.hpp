#pragma once
// A V4L2 capture device model behind the driver's syscall seam: formats, sizes,
// controls, mmap buffers and a frame source with knobs for stalls and bad frames.
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstdio>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "pinhole/drivers/v4l2/v4l2_detector.hpp"

namespace pinhole::test {

class FakeV4l2Device final : public drivers::v4l2::V4l2Io {
 public:
  // knobs
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16};
  std::uint32_t max_width = 640, max_height = 480;
  std::uint32_t stride_align = 1;     // bytesperline rounded up to this
  bool capture = true;                // V4L2_CAP_VIDEO_CAPTURE
  bool controls = true;               // exposure_absolute and gain
  int frames_before_stall = -1;       // after this many frames nothing more arrives
  int short_every = 0;                // every Nth frame arrives with too few bytes
  int error_every = 0;                // every Nth frame carries V4L2_BUF_FLAG_ERROR
  // what the driver did
  std::map<std::uint32_t, std::int32_t> control_values;
  int munmaps = 0;
  int streamons = 0;
  int reqbufs_zero = 0;
  bool open_now = false;

  static std::uint8_t grey(std::uint32_t x, std::uint32_t y, std::uint32_t seq) {
    return static_cast<std::uint8_t>((x + 2 * y + seq) & 0xff);
  }
  static std::uint16_t y16(std::uint32_t x, std::uint32_t y, std::uint32_t seq) {
    return static_cast<std::uint16_t>(((x + 2 * y + seq) * 97) & 0xffff);
  }

  int open(const std::string& path, int) override {
    if (path != "/dev/video0") return errno = ENOENT, -1;
    open_now = true;
    return kFd;
  }
  int close(int fd) override {
    if (fd != kFd) return errno = EBADF, -1;
    open_now = false;
    return 0;
  }
  void* mmap(std::size_t length, int, int, int fd, long offset) override {
    const std::size_t i = static_cast<std::size_t>(offset / kOffsetStep);
    if (fd != kFd || i >= memory_.size() || length != memory_[i].size()) return errno = EINVAL, MAP_FAILED;
    return memory_[i].data();
  }
  int munmap(void*, std::size_t) override { return ++munmaps, 0; }
  int poll(pollfd* fds, nfds_t, int) override {
    produce();
    fds[0].revents = done_.empty() ? 0 : POLLIN;
    return done_.empty() ? 0 : 1;
  }
  int ioctl(int fd, unsigned long request, void* arg) override {
    if (fd != kFd) return errno = EBADF, -1;
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* c = static_cast<v4l2_capability*>(arg);
        *c = {};
        std::snprintf(reinterpret_cast<char*>(c->driver), sizeof c->driver, "fakev4l2");
        std::snprintf(reinterpret_cast<char*>(c->card), sizeof c->card, "Fake V4L2 camera");
        std::snprintf(reinterpret_cast<char*>(c->bus_info), sizeof c->bus_info, "platform:fake");
        c->device_caps = V4L2_CAP_STREAMING | (capture ? V4L2_CAP_VIDEO_CAPTURE : V4L2_CAP_VIDEO_OUTPUT);
        c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
        return 0;
      }
      case VIDIOC_QUERYCTRL: {
        auto* q = static_cast<v4l2_queryctrl*>(arg);
        if (!controls) return errno = EINVAL, -1;
        if (q->id == V4L2_CID_EXPOSURE_ABSOLUTE) return q->minimum = 1, q->maximum = 10000, 0;
        if (q->id == V4L2_CID_GAIN) return q->minimum = 0, q->maximum = 100, 0;
        return errno = EINVAL, -1;
      }
      case VIDIOC_S_CTRL: {
        auto* c = static_cast<v4l2_control*>(arg);
        control_values[c->id] = c->value;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* d = static_cast<v4l2_fmtdesc*>(arg);
        if (d->index >= formats.size()) return errno = EINVAL, -1;
        d->pixelformat = formats[d->index];
        return 0;
      }
      case VIDIOC_S_FMT: {
        if (streaming_) return errno = EBUSY, -1;
        auto& p = static_cast<v4l2_format*>(arg)->fmt.pix;
        bool known = false;
        for (auto f : formats) known = known || f == p.pixelformat;
        if (!known) p.pixelformat = formats.front();  // as drivers do: pick their own
        p.width = std::min(std::max(p.width, 16u), max_width);
        p.height = std::min(std::max(p.height, 16u), max_height);
        const std::uint32_t bpp = p.pixelformat == V4L2_PIX_FMT_Y16 || p.pixelformat == V4L2_PIX_FMT_YUYV ? 2 : 1;
        p.bytesperline = (p.width * bpp + stride_align - 1) / stride_align * stride_align;
        p.sizeimage = p.bytesperline * p.height;
        fmt_ = p;
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        if (streaming_) return errno = EBUSY, -1;
        memory_.clear();
        queued_.clear();
        done_.clear();
        if (r->count == 0) return ++reqbufs_zero, 0;
        r->count = std::min<__u32>(r->count, 8);
        for (__u32 i = 0; i < r->count; ++i) memory_.emplace_back(fmt_.sizeimage, 0);
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= memory_.size()) return errno = EINVAL, -1;
        b->length = static_cast<__u32>(memory_[b->index].size());
        b->m.offset = b->index * kOffsetStep;
        return 0;
      }
      case VIDIOC_QBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= memory_.size()) return errno = EINVAL, -1;
        queued_.push_back(b->index);
        return 0;
      }
      case VIDIOC_DQBUF: {
        if (done_.empty()) return errno = EAGAIN, -1;
        *static_cast<v4l2_buffer*>(arg) = done_.front();
        done_.pop_front();
        return 0;
      }
      case VIDIOC_STREAMON: return streaming_ = true, ++streamons, 0;
      case VIDIOC_STREAMOFF:
        streaming_ = false;
        queued_.clear();
        done_.clear();
        return 0;
      default:
        return errno = ENOTTY, -1;
    }
  }

 private:
  static constexpr int kFd = 42;
  static constexpr long kOffsetStep = 1 << 20;

  // Time passes between polls: every buffer queued by then has been filled.
  void produce() {
    while (streaming_ && !queued_.empty()) {
      if (frames_before_stall >= 0 && static_cast<int>(sequence_) >= frames_before_stall) return;
      const std::uint32_t i = queued_.front();
      queued_.pop_front();
      auto& mem = memory_[i];
      for (std::uint32_t y = 0; y < fmt_.height; ++y) {
        for (std::uint32_t x = 0; x < fmt_.width; ++x) {
          if (fmt_.pixelformat == V4L2_PIX_FMT_Y16) {
            const std::uint16_t v = y16(x, y, sequence_);
            std::memcpy(&mem[y * fmt_.bytesperline + 2 * x], &v, 2);
          } else {
            mem[y * fmt_.bytesperline + x] = grey(x, y, sequence_);
          }
        }
      }
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      b.sequence = sequence_;
      b.bytesused = fmt_.sizeimage;
      b.timestamp.tv_sec = 1000 + sequence_;
      ++sequence_;
      if (short_every && sequence_ % short_every == 0) b.bytesused /= 2;
      if (error_every && sequence_ % error_every == 0) b.flags |= V4L2_BUF_FLAG_ERROR;
      done_.push_back(b);
    }
  }

  bool streaming_ = false;
  v4l2_pix_format fmt_{};
  std::vector<std::vector<std::uint8_t>> memory_;
  std::deque<std::uint32_t> queued_;
  std::deque<v4l2_buffer> done_;
  std::uint32_t sequence_ = 0;
};

}  // namespace pinhole::test
