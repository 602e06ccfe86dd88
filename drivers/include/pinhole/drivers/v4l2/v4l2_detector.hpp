#pragma once
// Linux video capture devices (V4L2), mmap streaming, grey formats only.
//
// Profile section (driver: v4l2):
//   name: camera
//   device: /dev/video0
//   buffers: 4
//
// Every kernel call goes through V4l2Io so the driver can be tested against a
// device model without a kernel driver. Vendor, serial and device release come
// from sysfs: the attributes of the node's USB parent (idVendor, idProduct,
// manufacturer, product, serial, bcdDevice), found from the node's device
// number through <sysfs>/dev/char/MAJOR:MINOR.

#include <poll.h>
#include <sys/stat.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pinhole/drivers/camera_detector.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::drivers::v4l2 {

// The syscall seam: the system implementation forwards to the kernel.
class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  virtual int open(const std::string& path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, long offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
  virtual int fstat(int fd, struct stat* st) = 0;
  // Where sysfs is mounted ("/sys"); empty: no sysfs to ask (vendor and serial stay unknown).
  virtual std::string sysfs_root() const = 0;
};
std::shared_ptr<V4l2Io> system_io();

// The USB device a character device node belongs to, as sysfs describes it:
// the attributes of the nearest parent directory that has an idVendor.
struct UsbSysfsIdentity {
  std::string vendor_id;     // idVendor, 4 hex digits
  std::string product_id;    // idProduct
  std::string manufacturer;  // the device's own strings, where it has them
  std::string product;
  std::string serial;
  std::string bcd_device;    // device release number, BCD as sysfs shows it, e.g. "0105"
  std::string sysfs_path;    // the USB device's directory
  bool found() const { return !vendor_id.empty(); }
  // "1.05" for bcdDevice 0105; empty when there is none.
  std::string release() const;
};
// Empty (found() false) when the node has no sysfs entry or no USB parent.
UsbSysfsIdentity usb_identity_of_char_device(const std::string& sysfs_root, unsigned major, unsigned minor);

struct V4l2Config {
  std::string name = "camera";
  std::string device = "/dev/video0";
  int buffers = 4;
  static V4l2Config from_config(const ConfigNode& section);
};

// The current (or last) acquisition; grab_timeouts are poll timeouts.
struct V4l2Statistics : CameraFrameCounters {
  std::uint64_t short_frames = 0;   // bytesused below the image size: dropped
  std::uint64_t error_frames = 0;   // V4L2_BUF_FLAG_ERROR: dropped
};

// The identity: the card (QUERYCAP) as the model; for a USB camera the USB
// manufacturer string (or "USB vendor XXXX") as the vendor, its serial string,
// and its bcdDevice as the firmware (sysfs); the node, bus and kernel driver
// (and USB ids) as the connection.
class V4l2Detector final : public CameraDetector {
 public:
  V4l2Detector(const V4l2Config& config, std::shared_ptr<V4l2Io> io);
  ~V4l2Detector() override;
  V4l2Detector(const V4l2Detector&) = delete;
  V4l2Detector& operator=(const V4l2Detector&) = delete;

  std::string driver() const override { return "v4l2"; }
  void configure(const DetectorSettings& settings) override;
  void start() override;
  // V4L2 has no software trigger: frames free-run, and trigger() drops those
  // already captured so the next grab() returns one taken after it.
  void trigger() override;
  Frame grab(std::chrono::milliseconds timeout) override;
  void stop() override;

  const std::string& card() const { return card_; }
  const std::string& bus_info() const { return bus_info_; }
  const UsbSysfsIdentity& usb() const { return usb_; }
  bool has_exposure_control() const { return exposure_control_; }
  bool has_gain_control() const { return gain_control_; }
  const V4l2Statistics& statistics() const { return stats_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  DetectorCounters acquisition_counters() const override;
  int xioctl(unsigned long request, void* arg);
  [[noreturn]] void fail_errno(const std::string& command) const;
  void set_control(std::uint32_t id, const char* what, double value);
  void release_buffers();

  V4l2Config config_;
  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  std::string card_, bus_info_;
  UsbSysfsIdentity usb_;
  bool exposure_control_ = false;
  bool gain_control_ = false;
  bool streaming_ = false;
  std::uint32_t bytes_per_line_ = 0;
  std::vector<Buffer> buffers_;
  V4l2Statistics stats_;
};

}  // namespace pinhole::drivers::v4l2
