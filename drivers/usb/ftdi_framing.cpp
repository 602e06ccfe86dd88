// Pure FTDI helpers: baud-rate divisors and status-byte stripping.
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

#include "pinhole/drivers/usb/ftdi.hpp"

namespace pinhole::drivers::usb::ftdi {

BaudDivisor baud_divisor(int baud) {
  if (baud <= 0) throw std::invalid_argument(fmt::format("baud rate must be > 0 (got {})", baud));
  // Divisor in eighths of the 3 MHz clock; the chip takes an integer part and one
  // of the sub-integer fractions 0, 1/8, 1/4, 3/8, 1/2, 5/8, 3/4, 7/8.
  static constexpr std::uint32_t kFractionCode[8] = {0, 3, 2, 4, 1, 5, 6, 7};
  BaudDivisor d;
  if (baud >= 2'000'000) {  // the two special rates
    d.value = baud >= 3'000'000 * 0.97 ? 0 : 1;
    d.actual_baud = d.value == 0 ? 3'000'000 : 2'000'000;
  } else {
    const long eighths = std::lround(3'000'000.0 * 8.0 / baud);
    if (eighths < 16 || eighths > 0x3fff * 8 + 7) {
      throw std::invalid_argument(fmt::format("baud rate {} is outside the FTDI range", baud));
    }
    const std::uint32_t encoded = static_cast<std::uint32_t>(eighths >> 3) |
                                  (kFractionCode[eighths & 7] << 14);
    d.value = static_cast<std::uint16_t>(encoded & 0xffff);
    d.index = static_cast<std::uint16_t>(encoded >> 16);
    d.actual_baud = static_cast<int>(std::lround(3'000'000.0 * 8.0 / static_cast<double>(eighths)));
  }
  if (std::abs(d.actual_baud - baud) > baud * 0.03) {
    throw std::invalid_argument(fmt::format("baud rate {} is not reachable (nearest {})", baud, d.actual_baud));
  }
  return d;
}

void strip_status_bytes(std::span<const std::uint8_t> transfer, std::size_t packet_size,
                        std::vector<std::uint8_t>& out, std::uint16_t* modem_status) {
  if (packet_size <= kStatusBytes) {
    throw std::invalid_argument(fmt::format("packet size {} leaves no room for data", packet_size));
  }
  for (std::size_t at = 0; at < transfer.size(); at += packet_size) {
    const std::size_t chunk = std::min(packet_size, transfer.size() - at);
    if (chunk < kStatusBytes) {
      throw std::invalid_argument(
          fmt::format("{}-byte packet at offset {} lacks the 2 FTDI status bytes", chunk, at));
    }
    if (modem_status) *modem_status = static_cast<std::uint16_t>(transfer[at] | (transfer[at + 1] << 8));
    out.insert(out.end(), transfer.begin() + static_cast<std::ptrdiff_t>(at + kStatusBytes),
               transfer.begin() + static_cast<std::ptrdiff_t>(at + chunk));
  }
}

}  // namespace pinhole::drivers::usb::ftdi
