#pragma once
// A Thorlabs APT motion controller (TDC001, KDC101, ...) as the focus stage,
// over libusb with the FTDI set-up done by FtdiPort.
//
// Profile section (driver: thorlabs-apt):
//   name: focus
//   serial: "83000001"        # USB serial; optional when exactly one controller is attached
//   channel: 1
//   counts_per_um: 34.304     # encoder counts per micrometre (Z8 actuators: 34304 per mm)
//   travel_um: [0, 12000]     # enforced before every move
//   home_on_open: false
//   timeouts_ms: {reply: 500, move: 30000, home: 60000}
//   usb: {id: "0403:faf0", latency_timer_ms: 2, purge_dwell_ms: 50, timeout_ms: 1000}  # all optional

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/stage.hpp"
#include "pinhole/drivers/usb/apt_codec.hpp"
#include "pinhole/drivers/usb/ftdi.hpp"

namespace pinhole::drivers::usb {

struct AptStageConfig {
  std::string name = "focus";
  FtdiOptions usb;
  std::uint8_t channel = 1;
  double counts_per_um = 34.304;
  TravelLimits limits{0.0, 12000.0};
  bool home_on_open = false;
  std::chrono::milliseconds reply_timeout{500};
  std::chrono::milliseconds move_timeout{30000};
  std::chrono::milliseconds home_timeout{60000};

  static AptStageConfig from_config(const ConfigNode& section);
};

class AptStage final : public Stage {
 public:
  explicit AptStage(const AptStageConfig& config);
  ~AptStage() override;

  std::string name() const override { return config_.name; }
  std::string driver() const override { return "thorlabs-apt"; }
  // The USB manufacturer string (Thorlabs), HW_GET_INFO's model, serial and
  // firmware, and the USB bus and address.
  DeviceIdentity identity() const override;
  TravelLimits limits() const override { return config_.limits; }
  // Blocks until MOT_MOVE_HOMED (or the home timeout).
  void home() override;
  void move_to(double z_um) override;
  bool is_moving() override;
  double position_um() override;
  void stop() override;

  // Flashes the controller's front-panel LED.
  void identify();
  const apt::HardwareInfo& hardware() const { return hardware_; }
  const UsbDeviceInfo& usb_device() const { return port_->info(); }
  bool kernel_driver_was_detached() const { return port_->kernel_driver_was_detached(); }
  // The last status word a status-carrying message reported.
  std::optional<apt::StatusUpdate> last_status() const { return last_status_; }

  std::int32_t to_counts(double z_um) const;
  double to_um(std::int32_t counts) const;

 private:
  void send(const apt::Message& message, const std::string& command);
  // Reads until a message with `id` arrives; handles asynchronous ones on the way.
  apt::Message await(std::uint16_t id, const std::string& command, std::chrono::milliseconds timeout);
  // Reads what is there within `timeout` and handles it; true when anything arrived.
  bool pump(const std::string& command, std::chrono::milliseconds timeout);
  std::optional<apt::Message> next_message(const std::string& command);
  // Status updates, move completion, controller errors; false for anything else.
  bool handle_async(const apt::Message& message, const std::string& command);

  AptStageConfig config_;
  std::unique_ptr<FtdiPort> port_;
  apt::HardwareInfo hardware_;
  std::vector<std::uint8_t> rx_;
  std::deque<apt::Message> pending_;
  std::optional<apt::StatusUpdate> last_status_;
  bool moving_ = false;
  bool homed_ = false;
  std::string move_command_;  // the command of the move in progress
  std::chrono::steady_clock::time_point move_started_;
};

}  // namespace pinhole::drivers::usb
