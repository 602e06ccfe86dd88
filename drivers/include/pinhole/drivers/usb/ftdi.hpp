#pragma once
// FTDI USB-serial bridges (FT232BM/R) driven directly over libusb, as Thorlabs
// APT controllers (0403:faf0) need: no ftdi_sio, no /dev/ttyUSB.
//
// The chip's vendor requests (bmRequestType 0x40) configure the UART; every
// bulk IN packet (max packet size, 64 bytes at full speed) starts with two
// modem/line status bytes that are not data.

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace pinhole::drivers::usb {

namespace ftdi {
inline constexpr std::uint8_t kRequestOut = 0x40;  // vendor, host-to-device, device
inline constexpr std::uint8_t kRequestIn = 0xc0;
inline constexpr std::uint8_t SIO_RESET = 0x00;
inline constexpr std::uint8_t SIO_SET_MODEM_CTRL = 0x01;
inline constexpr std::uint8_t SIO_SET_FLOW_CTRL = 0x02;
inline constexpr std::uint8_t SIO_SET_BAUD_RATE = 0x03;
inline constexpr std::uint8_t SIO_SET_DATA = 0x04;
inline constexpr std::uint8_t SIO_POLL_MODEM_STATUS = 0x05;
inline constexpr std::uint8_t SIO_SET_LATENCY_TIMER = 0x09;
inline constexpr std::uint8_t SIO_GET_LATENCY_TIMER = 0x0a;
inline constexpr std::uint16_t SIO_RESET_SIO = 0;
inline constexpr std::uint16_t SIO_RESET_PURGE_RX = 1;
inline constexpr std::uint16_t SIO_RESET_PURGE_TX = 2;
inline constexpr std::uint16_t SIO_RTS_CTS_HS = 0x0100;  // in wIndex, with the port index
inline constexpr std::uint16_t SIO_SET_RTS_HIGH = 0x0202;
inline constexpr std::uint16_t kData8N1 = 0x0008;        // 8 data bits, no parity, 1 stop bit
inline constexpr std::uint16_t kPortA = 1;               // wIndex of the first (only) port
inline constexpr std::size_t kStatusBytes = 2;
inline constexpr std::uint8_t kEndpointIn = 0x81;
inline constexpr std::uint8_t kEndpointOut = 0x02;

// The divisor FT232BM/R chips take for `baud` from their 3 MHz clock, split into
// wValue and wIndex; throws std::invalid_argument for rates the chip cannot make
// within 3 %.
struct BaudDivisor {
  std::uint16_t value = 0;
  std::uint16_t index = 0;
  int actual_baud = 0;
};
BaudDivisor baud_divisor(int baud);

// Removes the two status bytes at the start of every `packet_size` chunk of a
// bulk IN transfer and appends the data to `out`. `modem_status` receives the
// last pair seen. Throws std::invalid_argument for a chunk shorter than 2 bytes.
void strip_status_bytes(std::span<const std::uint8_t> transfer, std::size_t packet_size,
                        std::vector<std::uint8_t>& out, std::uint16_t* modem_status = nullptr);
}  // namespace ftdi

// A USB device found by VID:PID, with its string descriptors.
struct UsbDeviceInfo {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  int bus = 0;
  int address = 0;
  std::string serial;
  std::string manufacturer;
  std::string product;
  std::string error;  // set when the device could not be opened to read its strings
};
// Every attached device with this VID:PID (opens each briefly for its strings).
std::vector<UsbDeviceInfo> find_usb_devices(std::uint16_t vendor_id, std::uint16_t product_id);

struct FtdiOptions {
  std::uint16_t vendor_id = 0x0403;
  std::uint16_t product_id = 0xfaf0;
  std::string serial;          // empty: the only matching device
  int baud = 115200;
  int latency_timer_ms = 2;    // the chip flushes a short IN packet after this long
  int purge_dwell_ms = 50;     // Thorlabs: wait 50 ms before and after purging
  int usb_timeout_ms = 1000;   // control and bulk OUT transfers
};

// One opened, configured FTDI port. Every failure is a DeviceError naming
// `device_name` and the command being carried out.
class FtdiPort {
 public:
  FtdiPort(const FtdiOptions& options, std::string device_name);
  ~FtdiPort();
  FtdiPort(const FtdiPort&) = delete;
  FtdiPort& operator=(const FtdiPort&) = delete;

  const UsbDeviceInfo& info() const { return info_; }
  bool kernel_driver_was_detached() const { return detached_kernel_driver_; }

  void write(std::span<const std::uint8_t> bytes, const std::string& command);
  // Waits up to `timeout` for one bulk IN transfer and appends its data
  // (status bytes removed) to `out`. Returns the number of data bytes (0 on timeout).
  std::size_t read(std::vector<std::uint8_t>& out, std::chrono::milliseconds timeout,
                   const std::string& command);
  void purge(const std::string& command);

 private:
  struct Usb;
  void control_out(std::uint8_t request, std::uint16_t value, std::uint16_t index, const std::string& what);
  [[noreturn]] void fail(const std::string& command, int libusb_error, const std::string& detail) const;

  std::string name_;
  FtdiOptions options_;
  std::unique_ptr<Usb> usb_;
  UsbDeviceInfo info_;
  bool detached_kernel_driver_ = false;
  std::size_t packet_size_ = 64;
};

}  // namespace pinhole::drivers::usb
