#include "pinhole/drivers/usb/apt_codec.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace pinhole::drivers::usb::apt {

namespace {

struct Shape {
  std::uint16_t id;
  const char* name;
  enum class Kind { HeaderOnly, Exact, AtLeast } kind;
  std::size_t data_bytes;
};

constexpr Shape kShapes[] = {
    {msg::HW_DISCONNECT, "HW_DISCONNECT", Shape::Kind::HeaderOnly, 0},
    {msg::HW_REQ_INFO, "HW_REQ_INFO", Shape::Kind::HeaderOnly, 0},
    {msg::HW_GET_INFO, "HW_GET_INFO", Shape::Kind::Exact, kHardwareInfoBytes},
    {msg::HW_START_UPDATEMSGS, "HW_START_UPDATEMSGS", Shape::Kind::HeaderOnly, 0},
    {msg::HW_STOP_UPDATEMSGS, "HW_STOP_UPDATEMSGS", Shape::Kind::HeaderOnly, 0},
    {msg::HW_NO_FLASH_PROGRAMMING, "HW_NO_FLASH_PROGRAMMING", Shape::Kind::HeaderOnly, 0},
    {msg::HW_RESPONSE, "HW_RESPONSE", Shape::Kind::HeaderOnly, 0},
    {msg::HW_RICHRESPONSE, "HW_RICHRESPONSE", Shape::Kind::AtLeast, 4},
    {msg::MOD_SET_CHANENABLESTATE, "MOD_SET_CHANENABLESTATE", Shape::Kind::HeaderOnly, 0},
    {msg::MOD_IDENTIFY, "MOD_IDENTIFY", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_REQ_POSCOUNTER, "MOT_REQ_POSCOUNTER", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_GET_POSCOUNTER, "MOT_GET_POSCOUNTER", Shape::Kind::Exact, 6},
    {msg::MOT_MOVE_HOME, "MOT_MOVE_HOME", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_MOVE_HOMED, "MOT_MOVE_HOMED", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_MOVE_ABSOLUTE, "MOT_MOVE_ABSOLUTE", Shape::Kind::Exact, 6},
    // Controllers differ in what follows the first 14 bytes (e.g. 20-byte updates).
    {msg::MOT_MOVE_COMPLETED, "MOT_MOVE_COMPLETED", Shape::Kind::AtLeast, kStatusBytes},
    {msg::MOT_MOVE_STOP, "MOT_MOVE_STOP", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_MOVE_STOPPED, "MOT_MOVE_STOPPED", Shape::Kind::AtLeast, kStatusBytes},
    {msg::MOT_REQ_STATUSUPDATE, "MOT_REQ_STATUSUPDATE", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_GET_STATUSUPDATE, "MOT_GET_STATUSUPDATE", Shape::Kind::AtLeast, kStatusBytes},
    {msg::MOT_REQ_DCSTATUSUPDATE, "MOT_REQ_DCSTATUSUPDATE", Shape::Kind::HeaderOnly, 0},
    {msg::MOT_GET_DCSTATUSUPDATE, "MOT_GET_DCSTATUSUPDATE", Shape::Kind::AtLeast, kStatusBytes},
    {msg::MOT_ACK_DCSTATUSUPDATE, "MOT_ACK_DCSTATUSUPDATE", Shape::Kind::HeaderOnly, 0},
};

const Shape* shape_of(std::uint16_t id) {
  for (const Shape& s : kShapes) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

std::uint16_t u16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
std::uint32_t u32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xff));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
}
// A fixed-size, NUL-padded ASCII field.
std::string text_field(std::span<const std::uint8_t> b, std::size_t at, std::size_t size) {
  std::string s;
  for (std::size_t i = at; i < at + size && b[i] != 0; ++i) {
    const char c = static_cast<char>(b[i]);
    s.push_back(c >= 0x20 && c < 0x7f ? c : '?');
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
void put_text(std::vector<std::uint8_t>& out, const std::string& s, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) out.push_back(i < s.size() ? static_cast<std::uint8_t>(s[i]) : 0);
}

void require(const Message& m, bool ok, std::uint16_t expected_id, const char* what) {
  if (!ok) {
    throw std::invalid_argument(fmt::format("{} is not a {} ({} with {} data bytes)", message_name(m.id),
                                            what, message_name(expected_id), m.data.size()));
  }
}

}  // namespace

std::string message_name(std::uint16_t id) {
  if (const Shape* s = shape_of(id)) return s->name;
  return fmt::format("0x{:04x}", id);
}

std::string hex(std::span<const std::uint8_t> bytes, std::size_t max_bytes) {
  std::string s;
  const std::size_t n = std::min(bytes.size(), max_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    if (i) s.push_back(' ');
    s += fmt::format("{:02x}", bytes[i]);
  }
  if (bytes.size() > n) s += fmt::format(" ... ({} bytes)", bytes.size());
  if (bytes.empty()) s = "(no bytes)";
  return s;
}

Message header_only(std::uint16_t id, std::uint8_t param1, std::uint8_t param2, std::uint8_t dest,
                    std::uint8_t source) {
  Message m;
  m.id = id;
  m.param1 = param1;
  m.param2 = param2;
  m.dest = dest;
  m.source = source;
  return m;
}

Message with_data(std::uint16_t id, std::vector<std::uint8_t> data, std::uint8_t dest, std::uint8_t source) {
  Message m;
  m.id = id;
  m.dest = dest;
  m.source = source;
  m.has_data = true;
  m.data = std::move(data);
  return m;
}

std::vector<std::uint8_t> encode(const Message& m) {
  if (m.has_data && m.data.size() > kMaxDataBytes) {
    throw std::invalid_argument(fmt::format("{}: {} data bytes exceed the APT limit of {}",
                                            message_name(m.id), m.data.size(), kMaxDataBytes));
  }
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderBytes + m.data.size());
  put_u16(out, m.id);
  if (m.has_data) {
    put_u16(out, static_cast<std::uint16_t>(m.data.size()));
    out.push_back(static_cast<std::uint8_t>(m.dest | kHasDataFlag));
    out.push_back(m.source);
    out.insert(out.end(), m.data.begin(), m.data.end());
  } else {
    out.push_back(m.param1);
    out.push_back(m.param2);
    out.push_back(m.dest);
    out.push_back(m.source);
  }
  return out;
}

Message req_info() { return header_only(msg::HW_REQ_INFO); }
Message identify(std::uint8_t channel) { return header_only(msg::MOD_IDENTIFY, channel); }
Message set_channel_enabled(std::uint8_t channel, bool enabled) {
  return header_only(msg::MOD_SET_CHANENABLESTATE, channel, enabled ? 0x01 : 0x02);
}
Message move_home(std::uint8_t channel) { return header_only(msg::MOT_MOVE_HOME, channel); }
Message move_absolute(std::uint8_t channel, std::int32_t position_counts) {
  std::vector<std::uint8_t> d;
  put_u16(d, channel);
  put_u32(d, static_cast<std::uint32_t>(position_counts));
  return with_data(msg::MOT_MOVE_ABSOLUTE, std::move(d));
}
Message move_stop(std::uint8_t channel, bool immediate) {
  return header_only(msg::MOT_MOVE_STOP, channel, immediate ? 0x01 : 0x02);
}
Message req_position(std::uint8_t channel) { return header_only(msg::MOT_REQ_POSCOUNTER, channel); }
Message req_status(std::uint8_t channel) { return header_only(msg::MOT_REQ_STATUSUPDATE, channel); }

ParseResult parse(std::span<const std::uint8_t> bytes) {
  ParseResult r;
  if (bytes.size() < kHeaderBytes) return r;  // Incomplete
  const auto malformed = [&](std::string why) {
    r.status = ParseResult::Status::Malformed;
    r.error = fmt::format("{} in header {}", why, hex(bytes.first(kHeaderBytes)));
    return r;
  };
  const std::uint16_t id = u16(bytes, 0);
  const bool has_data = (bytes[4] & kHasDataFlag) != 0;
  const std::uint8_t dest = bytes[4] & static_cast<std::uint8_t>(~kHasDataFlag);
  if (dest != kHost) return malformed(fmt::format("destination 0x{:02x} is not the host (0x01)", dest));
  const Shape* shape = shape_of(id);
  std::size_t length = 0;
  if (has_data) {
    length = u16(bytes, 2);
    if (length > kMaxDataBytes) {
      return malformed(fmt::format("data length {} exceeds {}", length, kMaxDataBytes));
    }
    if (shape) {
      if (shape->kind == Shape::Kind::HeaderOnly) {
        return malformed(fmt::format("{} carries {} data bytes but has none", shape->name, length));
      }
      if ((shape->kind == Shape::Kind::Exact && length != shape->data_bytes) ||
          (shape->kind == Shape::Kind::AtLeast && length < shape->data_bytes)) {
        return malformed(fmt::format("{} with {} data bytes (expected {}{})", shape->name, length,
                                     shape->kind == Shape::Kind::AtLeast ? "at least " : "",
                                     shape->data_bytes));
      }
    }
  } else if (shape && shape->kind != Shape::Kind::HeaderOnly) {
    return malformed(fmt::format("{} without its data packet", shape->name));
  }
  if (bytes.size() < kHeaderBytes + length) return r;  // Incomplete
  r.status = ParseResult::Status::Complete;
  r.consumed = kHeaderBytes + length;
  r.message.id = id;
  r.message.dest = dest;
  r.message.source = bytes[5];
  r.message.has_data = has_data;
  if (has_data) {
    r.message.data.assign(bytes.begin() + kHeaderBytes, bytes.begin() + static_cast<std::ptrdiff_t>(r.consumed));
  } else {
    r.message.param1 = bytes[2];
    r.message.param2 = bytes[3];
  }
  return r;
}

HardwareInfo decode_hardware_info(const Message& m) {
  require(m, m.id == msg::HW_GET_INFO && m.data.size() == kHardwareInfoBytes, msg::HW_GET_INFO, "hardware info");
  const std::span<const std::uint8_t> d(m.data);
  HardwareInfo info;
  info.serial = u32(d, 0);
  info.model = text_field(d, 4, 8);
  info.type = u16(d, 12);
  for (int i = 0; i < 4; ++i) info.firmware[i] = d[14 + i];
  info.notes = text_field(d, 18, 48);
  // 12 bytes reserved at 66..77
  info.hardware_version = u16(d, 78);
  info.mod_state = u16(d, 80);
  info.channels = u16(d, 82);
  return info;
}

std::vector<std::uint8_t> encode_hardware_info(const HardwareInfo& info) {
  std::vector<std::uint8_t> d;
  put_u32(d, info.serial);
  put_text(d, info.model, 8);
  put_u16(d, info.type);
  d.insert(d.end(), info.firmware.begin(), info.firmware.end());
  put_text(d, info.notes, 48);
  d.insert(d.end(), 12, 0);
  put_u16(d, info.hardware_version);
  put_u16(d, info.mod_state);
  put_u16(d, info.channels);
  return d;
}

PositionCounter decode_position(const Message& m) {
  require(m, m.id == msg::MOT_GET_POSCOUNTER && m.data.size() == 6, msg::MOT_GET_POSCOUNTER, "position counter");
  const std::span<const std::uint8_t> d(m.data);
  return {u16(d, 0), static_cast<std::int32_t>(u32(d, 2))};
}

bool carries_status(std::uint16_t id) {
  return id == msg::MOT_MOVE_COMPLETED || id == msg::MOT_MOVE_STOPPED || id == msg::MOT_GET_STATUSUPDATE ||
         id == msg::MOT_GET_DCSTATUSUPDATE;
}

StatusUpdate decode_status(const Message& m) {
  require(m, carries_status(m.id) && m.data.size() >= kStatusBytes, msg::MOT_GET_STATUSUPDATE, "status update");
  const std::span<const std::uint8_t> d(m.data);
  return {u16(d, 0), static_cast<std::int32_t>(u32(d, 2)), u32(d, 10)};
}

ControllerError decode_controller_error(const Message& m) {
  require(m, m.id == msg::HW_RICHRESPONSE && m.data.size() >= 4, msg::HW_RICHRESPONSE, "controller error");
  const std::span<const std::uint8_t> d(m.data);
  return {u16(d, 0), u16(d, 2), text_field(d, 4, d.size() - 4)};
}

}  // namespace pinhole::drivers::usb::apt
