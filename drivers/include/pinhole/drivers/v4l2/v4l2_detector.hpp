#pragma once
// Linux video capture devices (V4L2), mmap streaming, grey formats only.
//
// Profile section (driver: v4l2):
//   name: camera
//   device: /dev/video0
//   buffers: 4
//
// Every kernel call goes through V4l2Io so the driver can be tested against a
// device model without a kernel driver.

#include <poll.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"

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
};
std::shared_ptr<V4l2Io> system_io();

struct V4l2Config {
  std::string name = "camera";
  std::string device = "/dev/video0";
  int buffers = 4;
  static V4l2Config from_config(const ConfigNode& section);
};

struct V4l2Statistics {
  std::uint64_t delivered = 0;
  std::uint64_t short_frames = 0;   // bytesused below the image size: dropped
  std::uint64_t error_frames = 0;   // V4L2_BUF_FLAG_ERROR: dropped
  std::uint64_t stale = 0;          // queued before trigger(): dropped
  std::uint64_t poll_timeouts = 0;
};

class V4l2Detector final : public Detector {
 public:
  V4l2Detector(const V4l2Config& config, std::shared_ptr<V4l2Io> io);
  ~V4l2Detector() override;
  V4l2Detector(const V4l2Detector&) = delete;
  V4l2Detector& operator=(const V4l2Detector&) = delete;

  std::string name() const override { return config_.name; }
  std::string driver() const override { return "v4l2"; }
  void configure(const DetectorSettings& settings) override;
  DetectorSettings settings() const override { return settings_; }
  void start() override;
  // V4L2 has no software trigger: frames free-run, and trigger() drops those
  // already captured so the next grab() returns one taken after it.
  void trigger() override;
  Frame grab(std::chrono::milliseconds timeout) override;
  void stop() override;

  const std::string& card() const { return card_; }
  const std::string& bus_info() const { return bus_info_; }
  bool has_exposure_control() const { return exposure_control_; }
  bool has_gain_control() const { return gain_control_; }
  const V4l2Statistics& statistics() const { return stats_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  int xioctl(unsigned long request, void* arg);
  [[noreturn]] void fail(const std::string& command, const std::string& reply) const;
  [[noreturn]] void fail_errno(const std::string& command) const;
  void set_control(std::uint32_t id, const char* what, double value);
  void release_buffers();

  V4l2Config config_;
  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  std::string card_, bus_info_;
  bool exposure_control_ = false;
  bool gain_control_ = false;
  DetectorSettings settings_;
  bool configured_ = false;
  bool streaming_ = false;
  std::uint32_t bytes_per_line_ = 0;
  std::vector<Buffer> buffers_;
  V4l2Statistics stats_;
};

}  // namespace pinhole::drivers::v4l2
