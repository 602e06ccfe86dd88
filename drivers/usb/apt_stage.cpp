#include "pinhole/drivers/usb/apt_stage.hpp"

#include <cmath>
#include <limits>
#include <regex>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/drivers/device_error.hpp"

namespace pinhole::drivers::usb {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// How long one bulk read waits inside a blocking command, and inside is_moving().
constexpr milliseconds kReadSlice{20};
constexpr milliseconds kPollSlice{2};

std::uint16_t hex_id(const std::string& text, std::size_t at) {
  return static_cast<std::uint16_t>(std::stoul(text.substr(at, 4), nullptr, 16));
}

}  // namespace

AptStageConfig AptStageConfig::from_config(const ConfigNode& s) {
  s.allow_only({"driver", "name", "serial", "channel", "counts_per_um", "travel_um", "home_on_open",
                "timeouts_ms", "usb"});
  AptStageConfig c;
  c.name = s.string_or("name", c.name);
  if (auto serial = s.optional_child("serial")) {
    c.usb.serial = serial->as_string();
    if (c.usb.serial.empty() || c.usb.serial.size() > 126) serial->fail("must be a non-empty USB serial number");
  }
  c.channel = static_cast<std::uint8_t>(s.has("channel") ? s.integer_in("channel", 1, 4) : 1);
  c.counts_per_um = s.number_in("counts_per_um", 1e-3, 1e6);
  {
    const ConfigNode travel = s.child("travel_um");
    const auto v = travel.as_numbers();
    if (v.size() != 2 || !(v[0] < v[1])) travel.fail("must be [min, max] with min < max");
    const double max_counts = std::max(std::abs(v[0]), std::abs(v[1])) * c.counts_per_um;
    if (max_counts > std::numeric_limits<std::int32_t>::max()) {
      travel.fail(fmt::format("reaches {:.0f} encoder counts, beyond the controller's 32-bit range", max_counts));
    }
    c.limits = {v[0], v[1]};
  }
  c.home_on_open = s.boolean_or("home_on_open", false);
  if (auto t = s.optional_child("timeouts_ms")) {
    t->allow_only({"reply", "move", "home"});
    auto ms = [&](const char* key, milliseconds& out, long long max) {
      if (t->has(key)) out = milliseconds(t->integer_in(key, 1, max));
    };
    ms("reply", c.reply_timeout, 60'000);
    ms("move", c.move_timeout, 3'600'000);
    ms("home", c.home_timeout, 3'600'000);
  }
  if (auto u = s.optional_child("usb")) {
    u->allow_only({"id", "latency_timer_ms", "purge_dwell_ms", "timeout_ms"});
    if (auto id = u->optional_child("id")) {
      const std::string text = id->as_string();
      static const std::regex kId("^[0-9a-fA-F]{4}:[0-9a-fA-F]{4}$");
      if (!std::regex_match(text, kId)) id->fail(fmt::format("must be VID:PID in hex, like 0403:faf0 (got '{}')", text));
      c.usb.vendor_id = hex_id(text, 0);
      c.usb.product_id = hex_id(text, 5);
    }
    if (u->has("latency_timer_ms")) c.usb.latency_timer_ms = static_cast<int>(u->integer_in("latency_timer_ms", 1, 255));
    if (u->has("purge_dwell_ms")) c.usb.purge_dwell_ms = static_cast<int>(u->integer_in("purge_dwell_ms", 0, 1000));
    if (u->has("timeout_ms")) c.usb.usb_timeout_ms = static_cast<int>(u->integer_in("timeout_ms", 10, 60'000));
  }
  return c;
}

AptStage::AptStage(const AptStageConfig& config) : config_(config) {
  port_ = std::make_unique<FtdiPort>(config_.usb, config_.name);
  send(apt::header_only(apt::msg::HW_NO_FLASH_PROGRAMMING), "HW_NO_FLASH_PROGRAMMING");
  send(apt::header_only(apt::msg::HW_STOP_UPDATEMSGS), "HW_STOP_UPDATEMSGS");
  send(apt::req_info(), "HW_REQ_INFO");
  const apt::Message info = await(apt::msg::HW_GET_INFO, "HW_REQ_INFO", config_.reply_timeout);
  hardware_ = apt::decode_hardware_info(info);
  if (config_.channel > std::max<std::uint16_t>(hardware_.channels, 1)) {
    throw DeviceError(config_.name, "HW_REQ_INFO",
                      fmt::format("{} serial {} has {} channel(s); the profile asks for channel {}", hardware_.model,
                                  hardware_.serial, hardware_.channels, config_.channel));
  }
  send(apt::set_channel_enabled(config_.channel, true), "MOD_SET_CHANENABLESTATE");
  spdlog::info("{}: {} serial {} firmware {}.{}.{}, {} channel(s)", config_.name, hardware_.model, hardware_.serial,
               hardware_.firmware[2], hardware_.firmware[1], hardware_.firmware[0], hardware_.channels);
  if (config_.home_on_open) home();
}

AptStage::~AptStage() {
  if (moving_) {
    try {
      send(apt::move_stop(config_.channel, false), "MOT_MOVE_STOP");
    } catch (const std::exception& e) {
      spdlog::warn("{}: stopping on close: {}", config_.name, e.what());
    }
  }
}

std::int32_t AptStage::to_counts(double z_um) const {
  return static_cast<std::int32_t>(std::lround(z_um * config_.counts_per_um));
}
double AptStage::to_um(std::int32_t counts) const { return counts / config_.counts_per_um; }

void AptStage::send(const apt::Message& message, const std::string& command) {
  port_->write(apt::encode(message), command);
}

std::optional<apt::Message> AptStage::next_message(const std::string& command) {
  const apt::ParseResult r = apt::parse(rx_);
  switch (r.status) {
    case apt::ParseResult::Status::Incomplete:
      return std::nullopt;
    case apt::ParseResult::Status::Malformed: {
      const std::string bytes = apt::hex(rx_);
      rx_.clear();
      // The stream cannot be trusted after a corrupt header: drop what the chip holds.
      try {
        port_->purge(command + " (purge after a malformed reply)");
      } catch (const DeviceError&) {
      }
      throw DeviceError(config_.name, command, fmt::format("malformed reply: {}; bytes {}", r.error, bytes));
    }
    case apt::ParseResult::Status::Complete:
      break;
  }
  apt::Message m = r.message;
  rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(r.consumed));
  return m;
}

bool AptStage::pump(const std::string& command, milliseconds timeout) {
  const std::size_t n = port_->read(rx_, timeout, command);
  while (auto m = next_message(command)) pending_.push_back(std::move(*m));
  return n > 0;
}

bool AptStage::handle_async(const apt::Message& m, const std::string& command) {
  if (apt::carries_status(m.id)) {
    const apt::StatusUpdate s = apt::decode_status(m);
    last_status_ = s;
    if (m.id == apt::msg::MOT_MOVE_COMPLETED || m.id == apt::msg::MOT_MOVE_STOPPED) {
      moving_ = false;
    } else if (moving_ && !s.moving() && Clock::now() - move_started_ > milliseconds(50)) {
      // A status update after the move started saying the motor is idle.
      moving_ = false;
    }
    return true;
  }
  if (m.id == apt::msg::MOT_MOVE_HOMED) {
    homed_ = true;
    moving_ = false;
    return true;
  }
  if (m.id == apt::msg::HW_RICHRESPONSE) {
    const apt::ControllerError e = apt::decode_controller_error(m);
    throw DeviceError(config_.name, command,
                      fmt::format("controller error {} (about {}): {}", e.code, apt::message_name(e.message_id), e.text));
  }
  if (m.id == apt::msg::HW_RESPONSE) {
    throw DeviceError(config_.name, command, "controller reported an error (HW_RESPONSE)");
  }
  if (m.id == apt::msg::HW_DISCONNECT) {
    throw DeviceError(config_.name, command, "controller announced it is disconnecting (HW_DISCONNECT)");
  }
  return false;
}

apt::Message AptStage::await(std::uint16_t id, const std::string& command, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    while (!pending_.empty()) {
      apt::Message m = std::move(pending_.front());
      pending_.pop_front();
      if (m.id == id) return m;
      if (handle_async(m, command)) continue;
      throw DeviceError(config_.name, command,
                        fmt::format("unexpected reply {} while waiting for {}: {}", apt::message_name(m.id),
                                    apt::message_name(id), apt::hex(apt::encode(m))));
    }
    const auto now = Clock::now();
    if (now >= deadline) {
      throw TimeoutError(config_.name, command,
                         fmt::format("no {} within {} ms{}", apt::message_name(id), timeout.count(),
                                     rx_.empty() ? "" : fmt::format(" (partial bytes {})", apt::hex(rx_))));
    }
    pump(command, std::min(kReadSlice, std::chrono::duration_cast<milliseconds>(deadline - now) + milliseconds(1)));
  }
}

void AptStage::identify() { send(apt::identify(config_.channel), "MOD_IDENTIFY"); }

DeviceIdentity AptStage::identity() const {
  const UsbDeviceInfo& usb = port_->info();
  return {usb.manufacturer.empty() ? "Thorlabs" : usb.manufacturer, hardware_.model, std::to_string(hardware_.serial),
          fmt::format("{}.{}.{}", hardware_.firmware[2], hardware_.firmware[1], hardware_.firmware[0]),
          fmt::format("USB {:03d}:{:03d} ({:04x}:{:04x})", usb.bus, usb.address, usb.vendor_id, usb.product_id)};
}

void AptStage::home() {
  send(apt::move_home(config_.channel), "MOT_MOVE_HOME");
  moving_ = true;
  move_started_ = Clock::now();
  move_command_ = "MOT_MOVE_HOME";
  await(apt::msg::MOT_MOVE_HOMED, "MOT_MOVE_HOME", config_.home_timeout);
  homed_ = true;
  moving_ = false;
}

void AptStage::move_to(double z_um) {
  const std::string command = fmt::format("MOT_MOVE_ABSOLUTE to {:.4f} um", z_um);
  if (!std::isfinite(z_um) || !config_.limits.contains(z_um)) {
    throw DeviceError(config_.name, command,
                      fmt::format("refused: outside travel [{}, {}] um", config_.limits.min_um, config_.limits.max_um));
  }
  if (moving_) {
    throw DeviceError(config_.name, command, fmt::format("refused: {} still in progress", move_command_));
  }
  send(apt::move_absolute(config_.channel, to_counts(z_um)), command);
  moving_ = true;
  move_started_ = Clock::now();
  move_command_ = command;
}

bool AptStage::is_moving() {
  if (!moving_) return false;
  // Take what has arrived; a MOT_MOVE_COMPLETED ends the move.
  pump(move_command_, kPollSlice);
  while (!pending_.empty()) {
    apt::Message m = std::move(pending_.front());
    pending_.pop_front();
    if (!handle_async(m, move_command_)) {
      throw DeviceError(config_.name, move_command_,
                        fmt::format("unexpected message {} during the move: {}", apt::message_name(m.id),
                                    apt::hex(apt::encode(m))));
    }
  }
  if (moving_ && Clock::now() - move_started_ > config_.move_timeout) {
    const std::string command = move_command_;
    try {
      stop();
    } catch (const DeviceError& e) {
      spdlog::warn("{}: {}", config_.name, e.what());
    }
    throw TimeoutError(config_.name, command,
                       fmt::format("no MOT_MOVE_COMPLETED within {} ms", config_.move_timeout.count()));
  }
  return moving_;
}

double AptStage::position_um() {
  const std::string command = "MOT_REQ_POSCOUNTER";
  send(apt::req_position(config_.channel), command);
  const apt::Message reply = await(apt::msg::MOT_GET_POSCOUNTER, command, config_.reply_timeout);
  const apt::PositionCounter p = apt::decode_position(reply);
  if (p.channel != config_.channel) {
    throw DeviceError(config_.name, command,
                      fmt::format("reply for channel {}, asked for channel {}", p.channel, config_.channel));
  }
  return to_um(p.counts);
}

void AptStage::stop() {
  const std::string command = "MOT_MOVE_STOP";
  send(apt::move_stop(config_.channel, false), command);
  if (!moving_) return;  // an idle controller does not answer with MOT_MOVE_STOPPED
  const auto deadline = Clock::now() + config_.reply_timeout;
  while (moving_) {
    while (!pending_.empty()) {
      apt::Message m = std::move(pending_.front());
      pending_.pop_front();
      handle_async(m, command);  // MOVE_STOPPED or MOVE_COMPLETED ends it; others are ignored here
    }
    if (!moving_) break;
    if (Clock::now() >= deadline) {
      moving_ = false;
      throw TimeoutError(config_.name, command,
                         fmt::format("no MOT_MOVE_STOPPED within {} ms", config_.reply_timeout.count()));
    }
    pump(command, kReadSlice);
  }
}

}  // namespace pinhole::drivers::usb
