#pragma once
// Thorlabs APT (Advanced Positioning Technology) message codec: pure functions,
// no I/O. Every APT message starts with a 6-byte header:
//
//   header-only:  id(u16 LE) param1 param2 dest source
//   with data:    id(u16 LE) length(u16 LE) dest|0x80 source, then `length` bytes
//
// The host is 0x01; a single-channel USB controller is 0x50 ("generic USB unit").
// Multi-byte fields are little-endian; positions are signed 32-bit encoder counts.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pinhole::drivers::usb::apt {

inline constexpr std::uint8_t kHost = 0x01;
inline constexpr std::uint8_t kGenericUsbUnit = 0x50;
inline constexpr std::uint8_t kHasDataFlag = 0x80;
inline constexpr std::size_t kHeaderBytes = 6;
// No APT message comes close; anything longer is treated as a corrupt header.
inline constexpr std::size_t kMaxDataBytes = 255;

namespace msg {
inline constexpr std::uint16_t HW_DISCONNECT = 0x0002;
inline constexpr std::uint16_t HW_REQ_INFO = 0x0005;
inline constexpr std::uint16_t HW_GET_INFO = 0x0006;
inline constexpr std::uint16_t HW_START_UPDATEMSGS = 0x0011;
inline constexpr std::uint16_t HW_STOP_UPDATEMSGS = 0x0012;
inline constexpr std::uint16_t HW_NO_FLASH_PROGRAMMING = 0x0018;
inline constexpr std::uint16_t HW_RESPONSE = 0x0080;
inline constexpr std::uint16_t HW_RICHRESPONSE = 0x0081;
inline constexpr std::uint16_t MOD_SET_CHANENABLESTATE = 0x0210;
inline constexpr std::uint16_t MOD_IDENTIFY = 0x0223;
inline constexpr std::uint16_t MOT_REQ_POSCOUNTER = 0x0411;
inline constexpr std::uint16_t MOT_GET_POSCOUNTER = 0x0412;
inline constexpr std::uint16_t MOT_MOVE_HOME = 0x0443;
inline constexpr std::uint16_t MOT_MOVE_HOMED = 0x0444;
inline constexpr std::uint16_t MOT_MOVE_ABSOLUTE = 0x0453;
inline constexpr std::uint16_t MOT_MOVE_COMPLETED = 0x0464;
inline constexpr std::uint16_t MOT_MOVE_STOP = 0x0465;
inline constexpr std::uint16_t MOT_MOVE_STOPPED = 0x0466;
inline constexpr std::uint16_t MOT_REQ_STATUSUPDATE = 0x0480;
inline constexpr std::uint16_t MOT_GET_STATUSUPDATE = 0x0481;
inline constexpr std::uint16_t MOT_REQ_DCSTATUSUPDATE = 0x0490;
inline constexpr std::uint16_t MOT_GET_DCSTATUSUPDATE = 0x0491;
inline constexpr std::uint16_t MOT_ACK_DCSTATUSUPDATE = 0x0492;
}  // namespace msg

// Status bits of MOT_MOVE_COMPLETED / MOT_GET_(DC)STATUSUPDATE.
namespace status_bit {
inline constexpr std::uint32_t kForwardHardLimit = 0x00000001;
inline constexpr std::uint32_t kReverseHardLimit = 0x00000002;
inline constexpr std::uint32_t kMovingForward = 0x00000010;
inline constexpr std::uint32_t kMovingReverse = 0x00000020;
inline constexpr std::uint32_t kJoggingForward = 0x00000040;
inline constexpr std::uint32_t kJoggingReverse = 0x00000080;
inline constexpr std::uint32_t kHoming = 0x00000200;
inline constexpr std::uint32_t kHomed = 0x00000400;
inline constexpr std::uint32_t kMotionMask =
    kMovingForward | kMovingReverse | kJoggingForward | kJoggingReverse | kHoming;
}  // namespace status_bit

// "MOT_MOVE_HOME", or "0x1234" for an id this codec does not know.
std::string message_name(std::uint16_t id);
// "05 00 00 00 50 01": for error messages.
std::string hex(std::span<const std::uint8_t> bytes, std::size_t max_bytes = 96);

struct Message {
  std::uint16_t id = 0;
  std::uint8_t param1 = 0;  // header-only messages
  std::uint8_t param2 = 0;
  std::uint8_t dest = 0;    // without the has-data flag
  std::uint8_t source = 0;
  bool has_data = false;
  std::vector<std::uint8_t> data;
  bool operator==(const Message&) const = default;
};

// Host-to-controller messages (dest 0x50, source 0x01 unless given).
Message header_only(std::uint16_t id, std::uint8_t param1 = 0, std::uint8_t param2 = 0,
                    std::uint8_t dest = kGenericUsbUnit, std::uint8_t source = kHost);
Message with_data(std::uint16_t id, std::vector<std::uint8_t> data,
                  std::uint8_t dest = kGenericUsbUnit, std::uint8_t source = kHost);
std::vector<std::uint8_t> encode(const Message& message);

Message req_info();
Message identify(std::uint8_t channel);
Message set_channel_enabled(std::uint8_t channel, bool enabled);
Message move_home(std::uint8_t channel);
Message move_absolute(std::uint8_t channel, std::int32_t position_counts);
Message move_stop(std::uint8_t channel, bool immediate);
Message req_position(std::uint8_t channel);
Message req_status(std::uint8_t channel);

// Parses the message at the front of `bytes` (controller-to-host traffic).
struct ParseResult {
  enum class Status { Complete, Incomplete, Malformed };
  Status status = Status::Incomplete;
  Message message;         // Complete only
  std::size_t consumed = 0;  // Complete: bytes of the message
  std::string error;       // Malformed only: what is wrong
};
// Malformed when: the destination is not the host; a data length above
// kMaxDataBytes; a known message id with the wrong shape (data where none
// belongs, or a data length it never has).
ParseResult parse(std::span<const std::uint8_t> bytes);

// Payload decoders; each throws std::invalid_argument on a wrong id or length.
struct HardwareInfo {
  std::uint32_t serial = 0;
  std::string model;        // e.g. "TDC001"
  std::uint16_t type = 0;
  std::array<std::uint8_t, 4> firmware{};  // minor, interim, major, unused
  std::string notes;
  std::uint16_t hardware_version = 0;
  std::uint16_t mod_state = 0;
  std::uint16_t channels = 0;
};
inline constexpr std::size_t kHardwareInfoBytes = 84;
HardwareInfo decode_hardware_info(const Message& message);
std::vector<std::uint8_t> encode_hardware_info(const HardwareInfo& info);

struct PositionCounter {
  std::uint16_t channel = 0;
  std::int32_t counts = 0;
};
PositionCounter decode_position(const Message& message);

// MOT_MOVE_COMPLETED, MOT_MOVE_STOPPED, MOT_GET_STATUSUPDATE, MOT_GET_DCSTATUSUPDATE:
// channel(u16) position(i32) then 4 bytes (encoder count or velocity+reserved) and status(u32).
struct StatusUpdate {
  std::uint16_t channel = 0;
  std::int32_t position = 0;
  std::uint32_t status_bits = 0;
  bool moving() const { return (status_bits & status_bit::kMotionMask) != 0; }
};
inline constexpr std::size_t kStatusBytes = 14;
bool carries_status(std::uint16_t id);
StatusUpdate decode_status(const Message& message);

// HW_RICHRESPONSE: the controller's own error text.
struct ControllerError {
  std::uint16_t message_id = 0;
  std::uint16_t code = 0;
  std::string text;
};
ControllerError decode_controller_error(const Message& message);

}  // namespace pinhole::drivers::usb::apt
