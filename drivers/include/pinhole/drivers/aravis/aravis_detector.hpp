#pragma once
// GenICam cameras (GigE Vision, USB3 Vision) through Aravis 0.8.
//
// Profile section (driver: aravis):
//   name: camera
//   device: {id: "Basler-21234567"}   # or {serial: "21234567"}, {address: "192.168.1.20"};
//                                     # omitted: the only camera found
//   fake_interface: false             # enable Aravis's in-process Fake camera ("Fake_1")
//   buffers: 16                       # stream buffers
//   trigger: plan                     # plan (the plan's choice), software, free-run
//   frame_rate_hz: 30                 # free-run rate, 0.001-1e6 Hz; absent leaves the camera's setting
//   gv: {packet_resend: true, packet_size: 0, packet_timeout_ms: 20, frame_retention_ms: 200}
//
// Frames are checked against the configured size and format before they are
// returned; a buffer of any other status is counted and re-queued, never delivered.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pinhole/drivers/camera_detector.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::drivers::aravis {

struct AravisConfig {
  std::string name = "camera";
  enum class Select { First, Id, Serial, Address } select = Select::First;
  std::string device;  // the id, serial or address
  bool fake_interface = false;
  int buffers = 16;
  std::optional<TriggerMode> trigger;  // empty: the plan decides
  double frame_rate_hz = 0.0;  // 0: not given, the camera keeps its own
  bool packet_resend = true;
  int packet_size = 0;
  int packet_timeout_ms = 0;     // 0: Aravis default
  int frame_retention_ms = 0;    // 0: Aravis default

  static AravisConfig from_config(const ConfigNode& section);
};

// What happened to the buffers of the current (or last) acquisition.
struct AravisStatistics : CameraFrameCounters {
  std::uint64_t success = 0;             // buffers with status SUCCESS
  std::uint64_t timeout = 0;             // buffer status TIMEOUT
  std::uint64_t missing_packets = 0;
  std::uint64_t wrong_packet_id = 0;
  std::uint64_t size_mismatch = 0;       // status SIZE_MISMATCH
  std::uint64_t aborted = 0;
  std::uint64_t other_status = 0;        // UNKNOWN, CLEARED, FILLING, ...
  std::uint64_t wrong_geometry = 0;      // SUCCESS but not the configured size/format: dropped
  // Aravis's own stream statistics: n_completed_buffers, n_failures, n_underruns
  // and the stream's n_* infos (GigE Vision: n_resent_packets, n_missing_packets, ...).
  std::map<std::string, std::uint64_t> stream;
  std::uint64_t not_delivered() const {
    return timeout + missing_packets + wrong_packet_id + size_mismatch + aborted + other_status + wrong_geometry +
           stale;
  }
};

struct AravisDeviceListing {
  std::string id;
  std::string vendor;
  std::string model;
  std::string serial;
  std::string address;
  std::string protocol;
};
// Every camera Aravis can see now (GigE Vision discovery, USB3 Vision; Fake when enabled).
std::vector<AravisDeviceListing> list_aravis_cameras(bool include_fake = false);

// The identity is the camera's DeviceVendorName, DeviceModelName, serial and
// DeviceFirmwareVersion (DeviceVersion on older cameras).
class AravisDetector final : public CameraDetector {
 public:
  explicit AravisDetector(const AravisConfig& config);
  ~AravisDetector() override;
  AravisDetector(const AravisDetector&) = delete;
  AravisDetector& operator=(const AravisDetector&) = delete;

  std::string driver() const override { return "aravis"; }
  void configure(const DetectorSettings& settings) override;
  void start() override;
  void trigger() override;
  Frame grab(std::chrono::milliseconds timeout) override;
  void stop() override;

  // Read from the camera when it was opened.
  const std::string& vendor() const { return identity_.vendor; }
  const std::string& model() const { return identity_.model; }
  const std::string& serial() const { return identity_.serial; }
  const std::string& device_id() const { return device_id_; }
  const std::string& exposure_feature() const { return exposure_feature_; }
  const std::string& gain_feature() const { return gain_feature_; }
  TriggerMode effective_trigger() const { return trigger_; }
  // Counters of this acquisition plus the stream's statistics (refreshed on call).
  AravisStatistics statistics();

  // While acquiring: buffers queued for the camera to fill, and filled ones not
  // yet taken (arv_stream_get_n_buffers); {0, 0} when stopped.
  std::pair<int, int> stream_buffers() const;

  // The underlying ArvCamera* (for tests that reach the fake camera).
  void* native_camera() const;

 private:
  struct Impl;
  DetectorCounters acquisition_counters() const override;
  std::map<std::string, std::uint64_t> stream_statistics() const;
  void refresh_stream_statistics();

  AravisConfig config_;
  std::unique_ptr<Impl> impl_;
  bool running_ = false;
  TriggerMode trigger_ = TriggerMode::Software;
  std::string device_id_;
  std::string exposure_feature_, gain_feature_;
  bool gain_is_integer_ = false;
  bool has_black_level_ = false;
  AravisStatistics stats_;
  std::int64_t trigger_time_ns_ = 0;
};

}  // namespace pinhole::drivers::aravis
