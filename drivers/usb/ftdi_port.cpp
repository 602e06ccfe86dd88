// FTDI port over libusb: find by VID:PID and serial, detach ftdi_sio, claim,
// configure the UART with vendor control transfers, bulk I/O.
#include <libusb.h>

#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/usb/ftdi.hpp"

namespace pinhole::drivers::usb {

namespace {

std::string libusb_text(int rc) {
  if (rc == LIBUSB_ERROR_NO_DEVICE) return "device unplugged (LIBUSB_ERROR_NO_DEVICE)";
  return fmt::format("{} ({})", libusb_error_name(rc), libusb_strerror(static_cast<libusb_error>(rc)));
}

struct Context {
  libusb_context* ctx = nullptr;
  Context() {
    const int rc = libusb_init(&ctx);
    if (rc != 0) throw DeviceError("usb", "libusb_init", libusb_text(rc));
  }
  ~Context() {
    if (ctx) libusb_exit(ctx);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

struct DeviceList {
  libusb_device** list = nullptr;
  ssize_t count = 0;
  explicit DeviceList(libusb_context* ctx) {
    count = libusb_get_device_list(ctx, &list);
    if (count < 0) throw DeviceError("usb", "libusb_get_device_list", libusb_text(static_cast<int>(count)));
  }
  ~DeviceList() {
    if (list) libusb_free_device_list(list, 1);
  }
  DeviceList(const DeviceList&) = delete;
  DeviceList& operator=(const DeviceList&) = delete;
};

std::string string_descriptor(libusb_device_handle* h, std::uint8_t index) {
  if (index == 0) return {};
  unsigned char buf[256] = {};
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  if (n < 0) return {};
  return std::string(reinterpret_cast<const char*>(buf), static_cast<std::size_t>(n));
}

// Fills the string fields; returns the libusb error of the open, 0 when it worked.
int read_strings(libusb_device* dev, const libusb_device_descriptor& desc, UsbDeviceInfo& info,
                 libusb_device_handle* already_open = nullptr) {
  libusb_device_handle* h = already_open;
  if (!h) {
    const int rc = libusb_open(dev, &h);
    if (rc != 0) return rc;
  }
  info.serial = string_descriptor(h, desc.iSerialNumber);
  info.manufacturer = string_descriptor(h, desc.iManufacturer);
  info.product = string_descriptor(h, desc.iProduct);
  if (!already_open) libusb_close(h);
  return 0;
}

UsbDeviceInfo basic_info(libusb_device* dev, const libusb_device_descriptor& desc) {
  UsbDeviceInfo info;
  info.vendor_id = desc.idVendor;
  info.product_id = desc.idProduct;
  info.bus = libusb_get_bus_number(dev);
  info.address = libusb_get_device_address(dev);
  return info;
}

}  // namespace

std::vector<UsbDeviceInfo> find_usb_devices(std::uint16_t vendor_id, std::uint16_t product_id) {
  Context context;
  DeviceList devices(context.ctx);
  std::vector<UsbDeviceInfo> found;
  for (ssize_t i = 0; i < devices.count; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(devices.list[i], &desc) != 0) continue;
    if (desc.idVendor != vendor_id || desc.idProduct != product_id) continue;
    UsbDeviceInfo info = basic_info(devices.list[i], desc);
    if (const int rc = read_strings(devices.list[i], desc, info); rc != 0) info.error = libusb_text(rc);
    found.push_back(std::move(info));
  }
  return found;
}

struct FtdiPort::Usb {
  Context context;
  libusb_device_handle* handle = nullptr;
  bool claimed = false;
  ~Usb() {
    if (handle) {
      if (claimed) libusb_release_interface(handle, 0);
      libusb_close(handle);
    }
  }
};

FtdiPort::FtdiPort(const FtdiOptions& options, std::string device_name)
    : name_(std::move(device_name)), options_(options), usb_(std::make_unique<Usb>()) {
  const std::string id = fmt::format("{:04x}:{:04x}", options.vendor_id, options.product_id);
  const std::string open_command = fmt::format("open {}{}", id, options.serial.empty() ? "" : " serial " + options.serial);
  {
    DeviceList devices(usb_->context.ctx);
    std::vector<std::string> seen;
    // Without a serial every match is looked at: with two controllers
    // attached, opening whichever enumerates first could drive the wrong
    // stage, so that is refused below.
    std::vector<std::string> matches;
    for (ssize_t i = 0; i < devices.count && (!usb_->handle || options.serial.empty()); ++i) {
      libusb_device* dev = devices.list[i];
      libusb_device_descriptor desc{};
      if (libusb_get_device_descriptor(dev, &desc) != 0) continue;
      if (desc.idVendor != options.vendor_id || desc.idProduct != options.product_id) continue;
      libusb_device_handle* h = nullptr;
      if (const int rc = libusb_open(dev, &h); rc != 0) {
        seen.push_back(fmt::format("bus {} device {}: cannot open: {}", libusb_get_bus_number(dev),
                                   libusb_get_device_address(dev), libusb_text(rc)));
        continue;
      }
      UsbDeviceInfo info = basic_info(dev, desc);
      read_strings(dev, desc, info, h);
      if (!options.serial.empty() && info.serial != options.serial) {
        seen.push_back(fmt::format("serial {}", info.serial.empty() ? "(none)" : info.serial));
        libusb_close(h);
        continue;
      }
      matches.push_back(fmt::format("serial {}", info.serial.empty() ? "(none)" : info.serial));
      if (usb_->handle) {
        libusb_close(h);
        continue;
      }
      usb_->handle = h;
      info_ = std::move(info);
    }
    if (!usb_->handle) {
      throw DeviceError(name_, open_command,
                        seen.empty() ? std::string("no such USB device attached")
                                     : fmt::format("not found; attached {}: {}", id, fmt::join(seen, ", ")));
    }
    if (matches.size() > 1) {
      throw DeviceError(name_, open_command,
                        fmt::format("{} devices {} attached ({}); give the one to use as `serial`", matches.size(),
                                    id, fmt::join(matches, ", ")));
    }
  }
  libusb_device_handle* h = usb_->handle;
  if (libusb_kernel_driver_active(h, 0) == 1) {
    if (const int rc = libusb_detach_kernel_driver(h, 0); rc != 0) {
      fail("detach kernel driver (ftdi_sio)", rc, "");
    }
    detached_kernel_driver_ = true;
  }
  if (const int rc = libusb_claim_interface(h, 0); rc != 0) fail("claim interface 0", rc, "");
  usb_->claimed = true;

  // Max packet size of the IN endpoint decides where the status bytes sit.
  if (libusb_device* dev = libusb_get_device(h)) {
    const int mps = libusb_get_max_packet_size(dev, ftdi::kEndpointIn);
    if (mps > static_cast<int>(ftdi::kStatusBytes)) packet_size_ = static_cast<std::size_t>(mps);
  }

  ftdi::BaudDivisor divisor;
  try {
    divisor = ftdi::baud_divisor(options.baud);
  } catch (const std::invalid_argument& e) {
    throw DeviceError(name_, "FTDI set baud rate", e.what());
  }
  control_out(ftdi::SIO_RESET, ftdi::SIO_RESET_SIO, ftdi::kPortA, "FTDI reset");
  control_out(ftdi::SIO_SET_BAUD_RATE, divisor.value, divisor.index, fmt::format("FTDI set baud rate {}", options.baud));
  control_out(ftdi::SIO_SET_DATA, ftdi::kData8N1, ftdi::kPortA, "FTDI set line 8N1");
  std::this_thread::sleep_for(std::chrono::milliseconds(options.purge_dwell_ms));
  purge("FTDI purge");
  std::this_thread::sleep_for(std::chrono::milliseconds(options.purge_dwell_ms));
  control_out(ftdi::SIO_SET_FLOW_CTRL, 0, ftdi::SIO_RTS_CTS_HS | ftdi::kPortA, "FTDI set flow control RTS/CTS");
  control_out(ftdi::SIO_SET_MODEM_CTRL, ftdi::SIO_SET_RTS_HIGH, ftdi::kPortA, "FTDI set RTS");
  control_out(ftdi::SIO_SET_LATENCY_TIMER, static_cast<std::uint16_t>(options.latency_timer_ms), ftdi::kPortA,
              fmt::format("FTDI set latency timer {} ms", options.latency_timer_ms));
  spdlog::info("{}: FTDI {} serial {} on bus {} device {} ready ({} baud, {}kernel driver detached)", name_, id,
               info_.serial, info_.bus, info_.address, divisor.actual_baud, detached_kernel_driver_ ? "" : "no ");
}

FtdiPort::~FtdiPort() = default;

void FtdiPort::fail(const std::string& command, int libusb_error, const std::string& detail) const {
  throw DeviceError(name_, command, detail.empty() ? libusb_text(libusb_error) : libusb_text(libusb_error) + ": " + detail);
}

void FtdiPort::control_out(std::uint8_t request, std::uint16_t value, std::uint16_t index, const std::string& what) {
  const int rc = libusb_control_transfer(usb_->handle, ftdi::kRequestOut, request, value, index, nullptr, 0,
                                         static_cast<unsigned>(options_.usb_timeout_ms));
  if (rc < 0) fail(what, rc, "");
}

void FtdiPort::purge(const std::string& command) {
  control_out(ftdi::SIO_RESET, ftdi::SIO_RESET_PURGE_RX, ftdi::kPortA, command + " (RX)");
  control_out(ftdi::SIO_RESET, ftdi::SIO_RESET_PURGE_TX, ftdi::kPortA, command + " (TX)");
}

void FtdiPort::write(std::span<const std::uint8_t> bytes, const std::string& command) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    int transferred = 0;
    const int rc = libusb_bulk_transfer(usb_->handle, ftdi::kEndpointOut,
                                        const_cast<unsigned char*>(bytes.data() + sent),
                                        static_cast<int>(bytes.size() - sent), &transferred,
                                        static_cast<unsigned>(options_.usb_timeout_ms));
    if (rc != 0) fail(command, rc, fmt::format("sending {} bytes, {} sent", bytes.size(), sent + transferred));
    sent += static_cast<std::size_t>(transferred);
  }
}

std::size_t FtdiPort::read(std::vector<std::uint8_t>& out, std::chrono::milliseconds timeout, const std::string& command) {
  // Several packets per transfer; each carries its own status bytes.
  std::vector<std::uint8_t> buf(packet_size_ * 4);
  int transferred = 0;
  const unsigned ms = static_cast<unsigned>(std::max<long long>(1, timeout.count()));
  const int rc = libusb_bulk_transfer(usb_->handle, ftdi::kEndpointIn, buf.data(), static_cast<int>(buf.size()),
                                      &transferred, ms);
  if (rc == LIBUSB_ERROR_TIMEOUT && transferred == 0) return 0;
  if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT) fail(command, rc, "reading the reply");
  const std::size_t before = out.size();
  try {
    ftdi::strip_status_bytes(std::span(buf).first(static_cast<std::size_t>(transferred)), packet_size_, out);
  } catch (const std::invalid_argument& e) {
    throw DeviceError(name_, command, e.what());
  }
  return out.size() - before;
}

}  // namespace pinhole::drivers::usb
