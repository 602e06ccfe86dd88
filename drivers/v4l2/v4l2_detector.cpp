#include "pinhole/drivers/v4l2/v4l2_detector.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/v4l2/v4l2.hpp"

namespace pinhole::drivers::v4l2 {

namespace {

class SystemIo final : public V4l2Io {
 public:
  int open(const std::string& path, int flags) override { return ::open(path.c_str(), flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
  void* mmap(std::size_t length, int prot, int flags, int fd, long offset) override {
    return ::mmap(nullptr, length, prot, flags, fd, offset);
  }
  int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override { return ::poll(fds, count, timeout_ms); }
  int fstat(int fd, struct stat* st) override { return ::fstat(fd, st); }
  std::string sysfs_root() const override { return "/sys"; }
};

std::uint32_t fourcc_of(PixelFormat f) { return f == PixelFormat::Mono16 ? V4L2_PIX_FMT_Y16 : V4L2_PIX_FMT_GREY; }

std::string fourcc_text(std::uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xff);
    s.push_back(c >= 0x20 && c < 0x7f ? c : '?');
  }
  return s;
}

std::string cstr(const __u8* s, std::size_t n) {
  return std::string(reinterpret_cast<const char*>(s), strnlen(reinterpret_cast<const char*>(s), n));
}

// A sysfs attribute's text without its trailing newline; empty when absent.
// Plain open/read, so umockdev's testbed (which wraps them) serves it in tests.
std::string read_attribute(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  char buffer[4096];
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  ::close(fd);
  std::string text(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\r')) text.pop_back();
  return text;
}

// The sysfs directory of the device whose node has this number, resolving the
// <root>/dev/char/M:m link by hand (readlink, not realpath, is what umockdev wraps).
std::filesystem::path device_directory(const std::string& sysfs_root, unsigned major, unsigned minor) {
  const std::filesystem::path link = std::filesystem::path(sysfs_root) / "dev" / "char" / fmt::format("{}:{}", major, minor);
  char target[4096];
  const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
  if (n <= 0) return {};
  const std::filesystem::path to(std::string(target, static_cast<std::size_t>(n)));
  return (to.is_absolute() ? to : link.parent_path() / to).lexically_normal();
}

std::string with_usb(const std::string& connection, const UsbSysfsIdentity& usb) {
  if (!usb.found()) return connection;
  return fmt::format("{}, USB {}:{}", connection, usb.vendor_id, usb.product_id);
}

}  // namespace

std::shared_ptr<V4l2Io> system_io() { return std::make_shared<SystemIo>(); }

std::string UsbSysfsIdentity::release() const {
  if (bcd_device.size() != 4) return bcd_device;
  const std::string major = bcd_device.substr(0, 2);
  return fmt::format("{}.{}", major[0] == '0' ? major.substr(1) : major, bcd_device.substr(2));
}

UsbSysfsIdentity usb_identity_of_char_device(const std::string& sysfs_root, unsigned major, unsigned minor) {
  UsbSysfsIdentity usb;
  if (sysfs_root.empty()) return usb;
  std::filesystem::path dir = device_directory(sysfs_root, major, minor);
  // video4linux/videoN -> the USB interface -> the USB device: a few levels at most.
  for (int level = 0; level < 12 && !dir.empty() && dir.has_relative_path(); ++level, dir = dir.parent_path()) {
    const std::string vendor = read_attribute(dir / "idVendor");
    if (vendor.empty()) continue;
    usb.vendor_id = vendor;
    usb.product_id = read_attribute(dir / "idProduct");
    usb.manufacturer = read_attribute(dir / "manufacturer");
    usb.product = read_attribute(dir / "product");
    usb.serial = read_attribute(dir / "serial");
    usb.bcd_device = read_attribute(dir / "bcdDevice");
    usb.sysfs_path = dir.string();
    break;
  }
  return usb;
}

V4l2Config V4l2Config::from_config(const ConfigNode& s) {
  s.allow_only({"driver", "name", "device", "buffers"});
  V4l2Config c;
  c.name = s.string_or("name", c.name);
  c.device = s.string_or("device", c.device);
  if (c.device.empty() || c.device[0] != '/') s.child("device").fail("must be an absolute path like /dev/video0");
  if (s.has("buffers")) c.buffers = static_cast<int>(s.integer_in("buffers", 2, 32));
  return c;
}

void V4l2Detector::fail_errno(const std::string& command) const {
  const int e = errno;
  fail(command, fmt::format("{} ({})", std::strerror(e), e == ENODEV ? "device gone" : std::to_string(e)));
}

int V4l2Detector::xioctl(unsigned long request, void* arg) {
  int r;
  do {
    r = io_->ioctl(fd_, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

V4l2Detector::V4l2Detector(const V4l2Config& config, std::shared_ptr<V4l2Io> io)
    : CameraDetector(config.name), config_(config), io_(std::move(io)) {
  fd_ = io_->open(config_.device, O_RDWR | O_NONBLOCK);
  if (fd_ < 0) fail_errno("open " + config_.device);
  v4l2_capability cap{};
  if (xioctl(VIDIOC_QUERYCAP, &cap) != 0) {
    const int e = errno;
    io_->close(fd_);
    fd_ = -1;
    errno = e;
    fail_errno("VIDIOC_QUERYCAP");
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  card_ = cstr(cap.card, sizeof cap.card);
  bus_info_ = cstr(cap.bus_info, sizeof cap.bus_info);
  identity_.model = card_;
  identity_.connection = fmt::format("{} ({}, driver {} {}.{}.{})", config_.device, bus_info_,
                                     cstr(cap.driver, sizeof cap.driver), (cap.version >> 16) & 0xff,
                                     (cap.version >> 8) & 0xff, cap.version & 0xff);
  struct stat st {};
  if (io_->fstat(fd_, &st) == 0 && S_ISCHR(st.st_mode)) {
    usb_ = usb_identity_of_char_device(io_->sysfs_root(), ::major(st.st_rdev), ::minor(st.st_rdev));
  }
  if (usb_.found()) {
    identity_.vendor = usb_.manufacturer.empty() ? "USB vendor " + usb_.vendor_id : usb_.manufacturer;
    identity_.serial = usb_.serial;
    identity_.firmware = usb_.release();
    if (identity_.model.empty()) identity_.model = usb_.product;
    identity_.connection = with_usb(identity_.connection, usb_);
  }
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    io_->close(fd_);
    fd_ = -1;
    fail("VIDIOC_QUERYCAP", fmt::format("{} ({}) is not a streaming capture device (caps 0x{:08x})", card_,
                                        config_.device, caps));
  }
  v4l2_queryctrl q{};
  q.id = V4L2_CID_EXPOSURE_ABSOLUTE;
  exposure_control_ = xioctl(VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED);
  q = {};
  q.id = V4L2_CID_GAIN;
  gain_control_ = xioctl(VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED);
  spdlog::info("{}: {} ({}) on {}{}; exposure control {}, gain control {}", config_.name, card_, bus_info_,
               config_.device,
               usb_.found() ? fmt::format(", USB {}:{} {} serial {}", usb_.vendor_id, usb_.product_id, identity_.vendor,
                                          usb_.serial.empty() ? "(none)" : usb_.serial)
                            : "",
               exposure_control_ ? "yes" : "no", gain_control_ ? "yes" : "no");
}

V4l2Detector::~V4l2Detector() {
  try {
    stop();
  } catch (const std::exception& e) {
    spdlog::warn("{}: stopping on close: {}", config_.name, e.what());
  }
  release_buffers();
  if (fd_ >= 0) io_->close(fd_);
}

void V4l2Detector::set_control(std::uint32_t id, const char* what, double value) {
  v4l2_queryctrl q{};
  q.id = id;
  if (xioctl(VIDIOC_QUERYCTRL, &q) != 0) fail_errno(fmt::format("VIDIOC_QUERYCTRL {}", what));
  const long long v = std::llround(value);
  const std::string command = fmt::format("VIDIOC_S_CTRL {} = {}", what, v);
  if (v < q.minimum || v > q.maximum) fail(command, fmt::format("outside [{}, {}]", q.minimum, q.maximum));
  v4l2_control c{};
  c.id = id;
  c.value = static_cast<__s32>(v);
  if (xioctl(VIDIOC_S_CTRL, &c) != 0) fail_errno(command);
}

void V4l2Detector::configure(const DetectorSettings& s) {
  if (streaming_) fail("configure", "refused while streaming; stop() first");
  const std::string fmt_name = s.format == PixelFormat::Mono16 ? "Y16" : "GREY";
  const std::string command = fmt::format("VIDIOC_S_FMT {} {}x{}", fmt_name, s.roi.width, s.roi.height);
  if (s.roi.x != 0 || s.roi.y != 0) fail(command, "V4L2 capture here takes whole frames: ROI offset must be 0");
  // Does the device offer the format at all?
  bool offered = false;
  std::vector<std::string> formats;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_ENUM_FMT, &d) != 0) break;
    formats.push_back(fourcc_text(d.pixelformat));
    offered = offered || d.pixelformat == fourcc_of(s.format);
  }
  if (!offered) fail(command, fmt::format("format not offered (device has {})", fmt::join(formats, ", ")));
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.width = s.roi.width;
  f.fmt.pix.height = s.roi.height;
  f.fmt.pix.pixelformat = fourcc_of(s.format);
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(VIDIOC_S_FMT, &f) != 0) fail_errno(command);
  if (f.fmt.pix.pixelformat != fourcc_of(s.format) || f.fmt.pix.width != s.roi.width ||
      f.fmt.pix.height != s.roi.height) {
    fail(command, fmt::format("device chose {} {}x{}", fourcc_text(f.fmt.pix.pixelformat), f.fmt.pix.width,
                              f.fmt.pix.height));
  }
  const std::uint32_t row = s.roi.width * static_cast<std::uint32_t>(bytes_per_pixel(s.format));
  bytes_per_line_ = std::max(f.fmt.pix.bytesperline, row);
  if (exposure_control_) {
    set_control(V4L2_CID_EXPOSURE_ABSOLUTE, "exposure_absolute (100 us)", s.exposure_us / 100.0);
  }
  if (gain_control_) {
    set_control(V4L2_CID_GAIN, "gain", s.gain);
  } else if (s.gain != 0.0) {
    fail(fmt::format("gain {}", s.gain), "device has no gain control; use gain 0 in the plan");
  }
  // V4L2 has no control that means a black-level offset in ADC units (brightness is not one).
  if (s.offset != 0.0) {
    fail(fmt::format("offset {}", s.offset), "V4L2 devices take no black-level offset; use offset 0 in the plan");
  }
  settings_ = s;
  configured_ = true;
}

void V4l2Detector::release_buffers() {
  for (Buffer& b : buffers_) {
    if (b.start) io_->munmap(b.start, b.length);
  }
  buffers_.clear();
}

void V4l2Detector::start() {
  if (!configured_) fail("start", "configure() first");
  if (streaming_) return;
  v4l2_requestbuffers req{};
  req.count = static_cast<__u32>(config_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(VIDIOC_REQBUFS, &req) != 0) fail_errno(fmt::format("VIDIOC_REQBUFS {}", config_.buffers));
  if (req.count < 2) fail("VIDIOC_REQBUFS", fmt::format("device granted {} buffers", req.count));
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(VIDIOC_QUERYBUF, &b) != 0) fail_errno(fmt::format("VIDIOC_QUERYBUF {}", i));
    void* p = io_->mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<long>(b.m.offset));
    if (p == MAP_FAILED) fail_errno(fmt::format("mmap buffer {}", i));
    buffers_.push_back({p, b.length});
    if (xioctl(VIDIOC_QBUF, &b) != 0) fail_errno(fmt::format("VIDIOC_QBUF {}", i));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(VIDIOC_STREAMON, &type) != 0) fail_errno("VIDIOC_STREAMON");
  streaming_ = true;
  stats_ = {};
  open_acquisition();
}

void V4l2Detector::trigger() {
  if (!streaming_) fail("trigger", "not streaming");
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &b) != 0) {
      if (errno == EAGAIN) return;
      fail_errno("VIDIOC_DQBUF (dropping frames before the trigger)");
    }
    ++stats_.stale;
    if (xioctl(VIDIOC_QBUF, &b) != 0) fail_errno("VIDIOC_QBUF");
  }
}

Frame V4l2Detector::grab(std::chrono::milliseconds timeout) {
  if (!streaming_) fail("grab", "not streaming");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const std::size_t row = std::size_t{settings_.roi.width} * bytes_per_pixel(settings_.format);
  const std::size_t expected = row * settings_.roi.height;
  const std::size_t needed = std::size_t{bytes_per_line_} * (settings_.roi.height - 1) + row;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int r = left.count() > 0 ? io_->poll(&p, 1, static_cast<int>(left.count())) : 0;
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail_errno("poll");
    if (r == 0) {
      ++stats_.grab_timeouts;
      throw TimeoutError(config_.name, "grab", fmt::format("no frame within {} ms (poll timed out)", timeout.count()));
    }
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) fail("poll", fmt::format("revents 0x{:x} (device gone?)", p.revents));
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &b) != 0) {
      if (errno == EAGAIN) continue;
      fail_errno("VIDIOC_DQBUF");
    }
    if (b.index >= buffers_.size()) fail("VIDIOC_DQBUF", fmt::format("buffer index {} out of range", b.index));
    const Buffer& buf = buffers_[b.index];
    const bool error = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
    const bool short_frame = b.bytesused < needed || buf.length < needed;
    if (error || short_frame) {
      ++(error ? stats_.error_frames : stats_.short_frames);
      if (xioctl(VIDIOC_QBUF, &b) != 0) fail_errno("VIDIOC_QBUF");
      continue;
    }
    Frame f;
    f.width = settings_.roi.width;
    f.height = settings_.roi.height;
    f.format = settings_.format;
    f.pixels.resize(expected);
    const auto* src = static_cast<const std::uint8_t*>(buf.start);
    for (std::uint32_t y = 0; y < settings_.roi.height; ++y) {
      std::memcpy(f.pixels.data() + y * row, src + std::size_t{y} * bytes_per_line_, row);
    }
    f.meta.sequence = b.sequence;
    f.meta.detector = frame_device();
    f.meta.detector_time_s = static_cast<double>(b.timestamp.tv_sec) + b.timestamp.tv_usec * 1e-6;
    if (xioctl(VIDIOC_QBUF, &b) != 0) fail_errno("VIDIOC_QBUF");
    ++stats_.delivered;
    return f;
  }
}

DetectorCounters V4l2Detector::acquisition_counters() const {
  return {{{"delivered", stats_.delivered},
           {"stale", stats_.stale},
           {"grab_timeouts", stats_.grab_timeouts},
           {"short_frames", stats_.short_frames},
           {"error_frames", stats_.error_frames}},
          {}};
}

void V4l2Detector::stop() {
  if (!streaming_) return;
  streaming_ = false;
  close_acquisition();
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int off = xioctl(VIDIOC_STREAMOFF, &type);
  const int e = errno;
  release_buffers();
  v4l2_requestbuffers req{};
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  xioctl(VIDIOC_REQBUFS, &req);  // count 0 frees them
  if (off != 0) {
    errno = e;
    fail_errno("VIDIOC_STREAMOFF");
  }
}

void register_drivers(Registry& registry) {
  registry.add_detector(
      "v4l2",
      [](const ConfigNode& section, DeviceContext&) -> std::unique_ptr<Detector> {
        return std::make_unique<V4l2Detector>(V4l2Config::from_config(section), system_io());
      },
      [](const ConfigNode& section) { V4l2Config::from_config(section); });
}

std::vector<V4l2Listing> list_capture_devices() {
  std::vector<V4l2Listing> out;
  std::error_code ec;
  std::vector<std::string> nodes;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("video", 0) == 0) nodes.push_back(entry.path().string());
  }
  std::sort(nodes.begin(), nodes.end());
  for (const std::string& path : nodes) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
    if (fd < 0) continue;
    v4l2_capability cap{};
    if (::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0) {
      const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
      if ((caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING)) {
        V4l2Listing l{path, cstr(cap.card, sizeof cap.card), cstr(cap.bus_info, sizeof cap.bus_info), {}, {}, {}, {}};
        struct stat st {};
        if (::fstat(fd, &st) == 0 && S_ISCHR(st.st_mode)) {
          const UsbSysfsIdentity usb = usb_identity_of_char_device("/sys", ::major(st.st_rdev), ::minor(st.st_rdev));
          if (usb.found()) {
            l.vendor = usb.manufacturer.empty() ? "USB vendor " + usb.vendor_id : usb.manufacturer;
            l.serial = usb.serial;
            l.usb_id = usb.vendor_id + ":" + usb.product_id;
          }
        }
        for (std::uint32_t i = 0;; ++i) {
          v4l2_fmtdesc d{};
          d.index = i;
          d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
          if (::ioctl(fd, VIDIOC_ENUM_FMT, &d) != 0) break;
          if (d.pixelformat == V4L2_PIX_FMT_GREY) l.grey_formats.push_back("GREY");
          if (d.pixelformat == V4L2_PIX_FMT_Y16) l.grey_formats.push_back("Y16");
        }
        out.push_back(std::move(l));
      }
    }
    ::close(fd);
  }
  return out;
}

}  // namespace pinhole::drivers::v4l2
