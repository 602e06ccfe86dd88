#pragma once
// A V4L2 capture device model behind the driver's syscall seam: formats, sizes,
// inputs, controls, mmap buffers and a frame source with knobs for stalls and
// bad frames. The unit tests call it directly; the preload shim
// (fake_v4l2_preload.cpp) serves it as /dev/videoN to real programs, so it
// answers what v4l2-ctl asks too (G_FMT, TRY_FMT, ENUM_FRAMESIZES, inputs,
// G_PARM, control enumeration).
#include <linux/version.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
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
  std::string path = "/dev/video0";
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16};
  std::uint32_t max_width = 640, max_height = 480;
  std::uint32_t stride_align = 1;     // bytesperline rounded up to this
  bool capture = true;                // V4L2_CAP_VIDEO_CAPTURE
  bool controls = true;               // exposure_absolute and gain
  int frames_before_stall = -1;       // after this many frames nothing more arrives
  int short_every = 0;                // every Nth frame arrives with too few bytes
  int error_every = 0;                // every Nth frame carries V4L2_BUF_FLAG_ERROR
  unsigned minor = 0;                 // the node is char device 81:minor
  std::string sysfs;                  // sysfs_root() for the driver; empty: none
  // what the driver did
  std::map<std::uint32_t, std::int32_t> control_values;
  int munmaps = 0;
  int streamons = 0;
  int reqbufs_zero = 0;
  bool open_now = false;
  std::uint64_t short_frames_made() const { return short_made_; }

  static constexpr const char* kDriver = "fakev4l2";
  static constexpr const char* kCard = "Fake V4L2 camera";
  static constexpr const char* kBusInfo = "platform:fake";

  static std::uint8_t grey(std::uint32_t x, std::uint32_t y, std::uint32_t seq) {
    return static_cast<std::uint8_t>((x + 2 * y + seq) & 0xff);
  }
  static std::uint16_t y16(std::uint32_t x, std::uint32_t y, std::uint32_t seq) {
    return static_cast<std::uint16_t>(((x + 2 * y + seq) * 97) & 0xffff);
  }

  int open(const std::string& p, int) override {
    if (p != path) return errno = ENOENT, -1;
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
  int fstat(int fd, struct stat* st) override {
    if (fd != kFd) return errno = EBADF, -1;
    *st = {};
    st->st_mode = S_IFCHR | 0660;
    st->st_rdev = makedev(81, minor);
    return 0;
  }
  std::string sysfs_root() const override { return sysfs; }
  int poll(pollfd* fds, nfds_t, int) override {
    produce();
    fds[0].revents = done_.empty() ? 0 : POLLIN;
    return done_.empty() ? 0 : 1;
  }
  // True when `address` is the start of one of the buffers mmap() handed out.
  bool owns(const void* address) const {
    for (const auto& m : memory_) {
      if (m.data() == address) return true;
    }
    return false;
  }

  int ioctl(int fd, unsigned long request, void* arg) override {
    if (fd != kFd) return errno = EBADF, -1;
    if (!arg) return errno = EFAULT, -1;  // v4l2-compliance passes null on purpose
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* c = static_cast<v4l2_capability*>(arg);
        *c = {};
        copy(c->driver, kDriver);
        copy(c->card, kCard);
        copy(c->bus_info, kBusInfo);
        c->version = KERNEL_VERSION(6, 1, 0);
        c->device_caps = V4L2_CAP_STREAMING | (capture ? V4L2_CAP_VIDEO_CAPTURE : V4L2_CAP_VIDEO_OUTPUT);
        c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* d = static_cast<v4l2_fmtdesc*>(arg);
        if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= formats.size()) return errno = EINVAL, -1;
        const std::uint32_t index = d->index;
        *d = {};
        d->index = index;
        d->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        d->pixelformat = formats[index];
        copy(d->description, description(formats[index]));
        return 0;
      }
      case VIDIOC_ENUM_FRAMESIZES: {
        auto* f = static_cast<v4l2_frmsizeenum*>(arg);
        if (f->index != 0 || !offered(f->pixel_format)) return errno = EINVAL, -1;
        f->type = V4L2_FRMSIZE_TYPE_STEPWISE;
        f->stepwise = {kMinSize, max_width, 1, kMinSize, max_height, 1};
        return 0;
      }
      case VIDIOC_G_FMT: {
        auto* f = static_cast<v4l2_format*>(arg);
        if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return errno = EINVAL, -1;
        f->fmt.pix = current();
        return 0;
      }
      case VIDIOC_TRY_FMT:
      case VIDIOC_S_FMT: {
        auto* f = static_cast<v4l2_format*>(arg);
        if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return errno = EINVAL, -1;
        if (request == VIDIOC_S_FMT && streaming_) return errno = EBUSY, -1;
        negotiate(f->fmt.pix);
        if (request == VIDIOC_S_FMT) fmt_ = f->fmt.pix;
        return 0;
      }
      case VIDIOC_ENUMINPUT: {
        auto* in = static_cast<v4l2_input*>(arg);
        if (in->index != 0) return errno = EINVAL, -1;
        *in = {};
        copy(in->name, "Camera 1");
        in->type = V4L2_INPUT_TYPE_CAMERA;
        return 0;
      }
      case VIDIOC_G_INPUT: return *static_cast<int*>(arg) = 0, 0;
      case VIDIOC_S_INPUT: return *static_cast<int*>(arg) == 0 ? 0 : (errno = EINVAL, -1);
      case VIDIOC_G_PARM: {
        auto* p = static_cast<v4l2_streamparm*>(arg);
        if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return errno = EINVAL, -1;
        p->parm.capture = {};
        p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
        p->parm.capture.timeperframe = {1, 30};
        p->parm.capture.readbuffers = 0;
        return 0;
      }
      case VIDIOC_QUERYCTRL: return query_control(*static_cast<v4l2_queryctrl*>(arg));
      case VIDIOC_QUERY_EXT_CTRL: {
        auto* q = static_cast<v4l2_query_ext_ctrl*>(arg);
        if (query_control(*q) != 0) return -1;
        q->elem_size = sizeof(std::int32_t);
        q->elems = 1;
        return 0;
      }
      case VIDIOC_G_CTRL: {
        auto* c = static_cast<v4l2_control*>(arg);
        const Control* known = exact_control(c->id);
        if (!known) return errno = EINVAL, -1;
        c->value = value_of(*known);
        return 0;
      }
      case VIDIOC_S_CTRL: {
        auto* c = static_cast<v4l2_control*>(arg);
        const Control* known = exact_control(c->id);
        if (!known) return errno = EINVAL, -1;
        if (c->value < known->minimum || c->value > known->maximum) return errno = ERANGE, -1;
        control_values[c->id] = c->value;
        return 0;
      }
      case VIDIOC_G_EXT_CTRLS: {
        auto* cs = static_cast<v4l2_ext_controls*>(arg);
        for (std::uint32_t i = 0; i < cs->count; ++i) {
          const Control* known = exact_control(cs->controls[i].id);
          if (!known) return cs->error_idx = i, errno = EINVAL, -1;
          cs->controls[i].value = value_of(*known);
        }
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) return errno = EINVAL, -1;
        if (streaming_) return errno = EBUSY, -1;
        memory_.clear();
        queued_.clear();
        done_.clear();
        if (r->count == 0) return ++reqbufs_zero, 0;
        r->count = std::min<__u32>(r->count, 8);
        const v4l2_pix_format f = current();
        for (__u32 i = 0; i < r->count; ++i) memory_.emplace_back(f.sizeimage, 0);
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
  static constexpr std::uint32_t kMinSize = 16;

  struct Control {
    std::uint32_t id;
    const char* name;
    std::int32_t minimum, maximum, default_value;
  };
  static constexpr Control kControls[] = {
      {V4L2_CID_GAIN, "Gain", 0, 100, 0},                                  // user class
      {V4L2_CID_EXPOSURE_ABSOLUTE, "Exposure Time, Absolute", 1, 10000, 100},  // camera class, 100 us
  };

  template <std::size_t N>
  static void copy(__u8 (&to)[N], const char* from) {
    std::snprintf(reinterpret_cast<char*>(to), N, "%s", from);
  }
  template <std::size_t N>
  static void copy(char (&to)[N], const char* from) {
    std::snprintf(to, N, "%s", from);
  }
  static const char* description(std::uint32_t f) {
    switch (f) {
      case V4L2_PIX_FMT_GREY: return "8-bit Greyscale";
      case V4L2_PIX_FMT_Y16: return "16-bit Greyscale";
      case V4L2_PIX_FMT_YUYV: return "YUYV 4:2:2";
      default: return "other";
    }
  }
  bool offered(std::uint32_t f) const { return std::find(formats.begin(), formats.end(), f) != formats.end(); }

  // As drivers do: an unknown format becomes the first one, sizes are clamped.
  void negotiate(v4l2_pix_format& p) const {
    if (!offered(p.pixelformat)) p.pixelformat = formats.front();
    p.width = std::min(std::max(p.width, kMinSize), max_width);
    p.height = std::min(std::max(p.height, kMinSize), max_height);
    p.field = V4L2_FIELD_NONE;
    const std::uint32_t bpp = p.pixelformat == V4L2_PIX_FMT_Y16 || p.pixelformat == V4L2_PIX_FMT_YUYV ? 2 : 1;
    p.bytesperline = (p.width * bpp + stride_align - 1) / stride_align * stride_align;
    p.sizeimage = p.bytesperline * p.height;
    p.colorspace = V4L2_COLORSPACE_RAW;
  }
  // Until S_FMT the device has its power-on format: the first one at full size.
  v4l2_pix_format current() const {
    if (fmt_.width != 0) return fmt_;
    v4l2_pix_format p{};
    p.pixelformat = formats.front();
    p.width = max_width;
    p.height = max_height;
    negotiate(p);
    return p;
  }

  // An exact id, or with V4L2_CTRL_FLAG_NEXT_CTRL the first control after it.
  const Control* find_control(std::uint32_t id) const {
    if (!controls) return nullptr;
    if (!(id & V4L2_CTRL_FLAG_NEXT_CTRL)) return exact_control(id);
    const std::uint32_t after = id & ~(V4L2_CTRL_FLAG_NEXT_CTRL | V4L2_CTRL_FLAG_NEXT_COMPOUND);
    for (const Control& c : kControls) {
      if (c.id > after) return &c;
    }
    return nullptr;
  }
  const Control* exact_control(std::uint32_t id) const {
    if (!controls) return nullptr;
    for (const Control& c : kControls) {
      if (c.id == id) return &c;
    }
    return nullptr;
  }
  // QUERYCTRL and QUERY_EXT_CTRL describe a control in the same fields.
  template <class Query>
  int query_control(Query& q) const {
    const Control* c = find_control(q.id);
    if (!c) return errno = EINVAL, -1;
    q = {};
    q.id = c->id;
    q.type = V4L2_CTRL_TYPE_INTEGER;
    copy(q.name, c->name);
    q.minimum = c->minimum;
    q.maximum = c->maximum;
    q.step = 1;
    q.default_value = c->default_value;
    return 0;
  }
  std::int32_t value_of(const Control& c) const {
    const auto it = control_values.find(c.id);
    return it == control_values.end() ? c.default_value : it->second;
  }

  // Time passes between polls: every buffer queued by then has been filled.
  void produce() {
    const v4l2_pix_format f = current();
    while (streaming_ && !queued_.empty()) {
      if (frames_before_stall >= 0 && static_cast<int>(sequence_) >= frames_before_stall) return;
      const std::uint32_t i = queued_.front();
      queued_.pop_front();
      auto& mem = memory_[i];
      for (std::uint32_t y = 0; y < f.height; ++y) {
        for (std::uint32_t x = 0; x < f.width; ++x) {
          if (f.pixelformat == V4L2_PIX_FMT_Y16) {
            const std::uint16_t v = y16(x, y, sequence_);
            std::memcpy(&mem[y * f.bytesperline + 2 * x], &v, 2);
          } else {
            mem[y * f.bytesperline + x] = grey(x, y, sequence_);
          }
        }
      }
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      b.sequence = sequence_;
      b.bytesused = f.sizeimage;
      b.length = static_cast<__u32>(mem.size());
      b.m.offset = i * kOffsetStep;
      b.field = V4L2_FIELD_NONE;
      b.timestamp.tv_sec = 1000 + sequence_;
      ++sequence_;
      if (short_every && sequence_ % short_every == 0) b.bytesused /= 2, ++short_made_;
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
  std::uint64_t short_made_ = 0;
};

}  // namespace pinhole::test
