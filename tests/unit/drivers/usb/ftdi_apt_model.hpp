#pragma once
// A programmable Thorlabs APT controller behind an FTDI FT232 bridge, emulated
// at the usbdevfs level on libumockdev: the real libusb (and so the real driver)
// talks to it through /dev/bus/usb/001/NNN as if it were plugged in.
//
// The model answers control transfers (string descriptors, FTDI vendor
// requests, which it records), bulk OUT (APT commands, parsed here
// independently of the driver's codec) and bulk IN (replies, each 64-byte
// packet led by the FTDI status bytes 01 60). It has knobs for the failures
// the driver must report: moves that never complete, garbage replies and
// unplugging.
//
// The test process must run with libumockdev-preload (see umockdev_reexec.cpp).

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pinhole::test {

struct ControlRecord {
  std::uint8_t request_type = 0;
  std::uint8_t request = 0;
  std::uint16_t value = 0;
  std::uint16_t index = 0;
  std::uint16_t length = 0;
};

struct AptModelBehaviour {
  std::string serial = "83000001";
  std::uint32_t apt_serial = 83000001;
  std::string model = "TDC001";
  bool complete_moves = true;      // false: a move never reports MOT_MOVE_COMPLETED
  int reads_per_move = 3;          // bulk IN transfers a move (or homing) takes
  bool garbage_position_reply = false;  // MOT_REQ_POSCOUNTER answered with junk
  int unplug_on_move = 0;          // unplugged when the Nth MOT_MOVE_ABSOLUTE arrives (0: never)
  bool idle_status_packets = false;  // an empty IN returns just 01 60 at once (real FTDI timing)
  bool status_updates = false;     // an unsolicited MOT_GET_DCSTATUSUPDATE before every reply
  bool wrong_reply_to_position = false;  // MOT_REQ_POSCOUNTER answered with HW_GET_INFO
  bool kernel_driver_bound = true; // ftdi_sio bound until the driver detaches it
};

class UsbTestbed;

class FtdiAptDevice {
 public:
  // Adds the device at bus 1, `devnum` to the testbed.
  FtdiAptDevice(UsbTestbed& testbed, int devnum, AptModelBehaviour behaviour);
  ~FtdiAptDevice();
  FtdiAptDevice(const FtdiAptDevice&) = delete;
  FtdiAptDevice& operator=(const FtdiAptDevice&) = delete;

  void unplug();

  // What the host did (thread-safe snapshots).
  std::vector<ControlRecord> vendor_requests() const;
  std::vector<std::uint16_t> apt_commands() const;
  std::vector<std::int32_t> move_targets() const;
  bool kernel_driver_bound() const;
  bool claimed() const;
  int identify_count() const;
  std::int32_t position_counts() const;
  void set_position_counts(std::int32_t counts);
  std::string devnode() const { return devnode_; }

  struct State;  // public so the C callback can reach it

 private:
  std::unique_ptr<State> state_;
  std::string devnode_;
  UsbTestbed& testbed_;
};

// One umockdev testbed with a thread that runs the ioctl handlers.
class UsbTestbed {
 public:
  UsbTestbed();
  ~UsbTestbed();
  UsbTestbed(const UsbTestbed&) = delete;
  UsbTestbed& operator=(const UsbTestbed&) = delete;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::test
