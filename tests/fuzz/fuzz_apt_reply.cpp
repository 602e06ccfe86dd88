// libFuzzer: Thorlabs APT controller-to-host traffic through apt::parse, each
// complete message through the payload decoders. Malformed input must be a
// Malformed result or std::invalid_argument from a decoder, never a crash.
#include <cstdint>
#include <span>
#include <stdexcept>

#include "pinhole/drivers/usb/apt_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace apt = pinhole::drivers::usb::apt;
  std::span<const std::uint8_t> rest(data, size);
  while (!rest.empty()) {
    const apt::ParseResult r = apt::parse(rest);
    if (r.status != apt::ParseResult::Status::Complete) break;
    if (r.consumed == 0 || r.consumed > rest.size()) __builtin_trap();  // the parser must make progress
    try {
      (void)apt::decode_hardware_info(r.message);
    } catch (const std::invalid_argument&) {
    }
    try {
      (void)apt::decode_position(r.message);
    } catch (const std::invalid_argument&) {
    }
    try {
      (void)apt::decode_status(r.message);
    } catch (const std::invalid_argument&) {
    }
    try {
      (void)apt::decode_controller_error(r.message);
    } catch (const std::invalid_argument&) {
    }
    (void)apt::message_name(r.message.id);
    (void)apt::hex(rest);
    rest = rest.subspan(r.consumed);
  }
  return 0;
}
