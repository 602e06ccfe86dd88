// The APT codec and the FTDI framing: pure functions, byte for byte.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/drivers/usb/apt_codec.hpp"
#include "pinhole/drivers/usb/ftdi.hpp"

namespace apt = pinhole::drivers::usb::apt;
namespace ftdi = pinhole::drivers::usb::ftdi;
using Bytes = std::vector<std::uint8_t>;
using ::testing::HasSubstr;

TEST(AptEncode, HeaderOnlyRequestsGoFromHostToTheUsbUnit) {
  EXPECT_EQ(apt::encode(apt::req_info()), (Bytes{0x05, 0x00, 0x00, 0x00, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::identify(1)), (Bytes{0x23, 0x02, 0x01, 0x00, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::move_home(1)), (Bytes{0x43, 0x04, 0x01, 0x00, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::req_position(1)), (Bytes{0x11, 0x04, 0x01, 0x00, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::move_stop(1, false)), (Bytes{0x65, 0x04, 0x01, 0x02, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::move_stop(1, true)), (Bytes{0x65, 0x04, 0x01, 0x01, 0x50, 0x01}));
  EXPECT_EQ(apt::encode(apt::set_channel_enabled(1, true)), (Bytes{0x10, 0x02, 0x01, 0x01, 0x50, 0x01}));
}

TEST(AptEncode, MoveAbsoluteCarriesChannelAndSignedCountsLittleEndian) {
  EXPECT_EQ(apt::encode(apt::move_absolute(1, 34304)),
            (Bytes{0x53, 0x04, 0x06, 0x00, 0xd0, 0x01, 0x01, 0x00, 0x00, 0x86, 0x00, 0x00}));
  EXPECT_EQ(apt::encode(apt::move_absolute(1, -2)),
            (Bytes{0x53, 0x04, 0x06, 0x00, 0xd0, 0x01, 0x01, 0x00, 0xfe, 0xff, 0xff, 0xff}));
}

TEST(AptEncode, RefusesOversizedData) {
  EXPECT_THROW(apt::encode(apt::with_data(0x1234, Bytes(256))), std::invalid_argument);
}

TEST(AptParse, IncompleteUntilHeaderAndDataAreThere) {
  const Bytes pos = {0x12, 0x04, 0x06, 0x00, 0x81, 0x50, 0x01, 0x00, 0x10, 0x27, 0x00, 0x00};
  for (std::size_t n = 0; n < pos.size(); ++n) {
    EXPECT_EQ(apt::parse(std::span(pos).first(n)).status, apt::ParseResult::Status::Incomplete) << n;
  }
  const auto r = apt::parse(pos);
  ASSERT_EQ(r.status, apt::ParseResult::Status::Complete);
  EXPECT_EQ(r.consumed, 12u);
  EXPECT_EQ(r.message.id, apt::msg::MOT_GET_POSCOUNTER);
  EXPECT_EQ(r.message.source, 0x50);
  const auto p = apt::decode_position(r.message);
  EXPECT_EQ(p.channel, 1);
  EXPECT_EQ(p.counts, 10000);
}

TEST(AptParse, TwoMessagesBackToBackParseOneAtATime) {
  Bytes b = {0x44, 0x04, 0x01, 0x00, 0x01, 0x50};  // MOVE_HOMED
  const Bytes pos = {0x12, 0x04, 0x06, 0x00, 0x81, 0x50, 0x01, 0x00, 0xff, 0xff, 0xff, 0xff};
  b.insert(b.end(), pos.begin(), pos.end());
  auto r = apt::parse(b);
  ASSERT_EQ(r.status, apt::ParseResult::Status::Complete);
  EXPECT_EQ(r.message.id, apt::msg::MOT_MOVE_HOMED);
  EXPECT_EQ(r.message.param1, 1);
  EXPECT_EQ(r.consumed, 6u);
  r = apt::parse(std::span(b).subspan(6));
  ASSERT_EQ(r.status, apt::ParseResult::Status::Complete);
  EXPECT_EQ(apt::decode_position(r.message).counts, -1);
}

TEST(AptParse, MalformedHeadersAreNamed) {
  // Not addressed to the host.
  auto r = apt::parse(Bytes{0x44, 0x04, 0x01, 0x00, 0x50, 0x01});
  EXPECT_EQ(r.status, apt::ParseResult::Status::Malformed);
  EXPECT_THAT(r.error, HasSubstr("not the host"));
  // Absurd length.
  r = apt::parse(Bytes{0x12, 0x04, 0x00, 0x10, 0x81, 0x50});
  EXPECT_EQ(r.status, apt::ParseResult::Status::Malformed);
  EXPECT_THAT(r.error, HasSubstr("exceeds"));
  // Known message with the wrong data length.
  r = apt::parse(Bytes{0x12, 0x04, 0x04, 0x00, 0x81, 0x50, 1, 0, 0, 0});
  EXPECT_EQ(r.status, apt::ParseResult::Status::Malformed);
  EXPECT_THAT(r.error, HasSubstr("MOT_GET_POSCOUNTER with 4 data bytes (expected 6)"));
  // Header-only message with a data packet.
  r = apt::parse(Bytes{0x44, 0x04, 0x02, 0x00, 0x81, 0x50, 0, 0});
  EXPECT_EQ(r.status, apt::ParseResult::Status::Malformed);
  // Data message in header-only form.
  r = apt::parse(Bytes{0x64, 0x04, 0x01, 0x00, 0x01, 0x50});
  EXPECT_EQ(r.status, apt::ParseResult::Status::Malformed);
  EXPECT_THAT(r.error, HasSubstr("MOT_MOVE_COMPLETED without its data packet"));
}

TEST(AptParse, UnknownIdsWithSaneHeadersParse) {
  const auto r = apt::parse(Bytes{0x34, 0x12, 0x02, 0x00, 0x81, 0x50, 0xaa, 0xbb});
  ASSERT_EQ(r.status, apt::ParseResult::Status::Complete);
  EXPECT_EQ(apt::message_name(r.message.id), "0x1234");
  EXPECT_EQ(r.message.data, (Bytes{0xaa, 0xbb}));
}

TEST(AptParse, RoundTripsEncode) {
  apt::Message m = apt::with_data(apt::msg::MOT_MOVE_COMPLETED, Bytes(14, 7), apt::kHost, 0x50);
  const auto r = apt::parse(apt::encode(m));
  ASSERT_EQ(r.status, apt::ParseResult::Status::Complete);
  EXPECT_EQ(r.message, m);
}

TEST(AptDecode, HardwareInfoRoundTripsAndRejectsWrongLengths) {
  apt::HardwareInfo info;
  info.serial = 83000001;
  info.model = "TDC001";
  info.type = 16;
  info.firmware = {3, 0, 1, 0};
  info.notes = "APT DC Motor Controller";
  info.hardware_version = 2;
  info.channels = 1;
  const Bytes d = apt::encode_hardware_info(info);
  ASSERT_EQ(d.size(), apt::kHardwareInfoBytes);
  const auto back = apt::decode_hardware_info(apt::with_data(apt::msg::HW_GET_INFO, d, 1, 0x50));
  EXPECT_EQ(back.serial, 83000001u);
  EXPECT_EQ(back.model, "TDC001");
  EXPECT_EQ(back.notes, "APT DC Motor Controller");
  EXPECT_EQ(back.channels, 1);
  EXPECT_EQ(back.hardware_version, 2);
  EXPECT_THROW(apt::decode_hardware_info(apt::with_data(apt::msg::HW_GET_INFO, Bytes(83), 1, 0x50)),
               std::invalid_argument);
  EXPECT_THROW(apt::decode_position(apt::with_data(apt::msg::HW_GET_INFO, Bytes(6), 1, 0x50)),
               std::invalid_argument);
}

TEST(AptDecode, StatusBitsTellMotion) {
  Bytes d = {1, 0, 0x10, 0x27, 0, 0, 0, 0, 0, 0, 0x10, 0, 0, 0x80};
  auto s = apt::decode_status(apt::with_data(apt::msg::MOT_GET_DCSTATUSUPDATE, d, 1, 0x50));
  EXPECT_EQ(s.position, 10000);
  EXPECT_TRUE(s.moving());
  d[10] = 0x00;
  d[11] = 0x04;  // homed, idle
  s = apt::decode_status(apt::with_data(apt::msg::MOT_MOVE_COMPLETED, d, 1, 0x50));
  EXPECT_FALSE(s.moving());
  EXPECT_EQ(s.status_bits & apt::status_bit::kHomed, apt::status_bit::kHomed);
}

TEST(AptDecode, ControllerErrorText) {
  Bytes d = {0x53, 0x04, 0x05, 0x00};
  const std::string text = "Position out of range";
  d.insert(d.end(), text.begin(), text.end());
  d.resize(68, 0);
  const auto e = apt::decode_controller_error(apt::with_data(apt::msg::HW_RICHRESPONSE, d, 1, 0x50));
  EXPECT_EQ(e.message_id, apt::msg::MOT_MOVE_ABSOLUTE);
  EXPECT_EQ(e.code, 5);
  EXPECT_EQ(e.text, text);
}

TEST(AptNames, KnownAndUnknown) {
  EXPECT_EQ(apt::message_name(apt::msg::MOT_MOVE_HOME), "MOT_MOVE_HOME");
  EXPECT_EQ(apt::message_name(0x0006), "HW_GET_INFO");
  EXPECT_EQ(apt::hex(Bytes{0x05, 0x00, 0x50}), "05 00 50");
}

TEST(FtdiFraming, StripsTwoStatusBytesFromEveryPacket) {
  Bytes transfer;
  Bytes expected;
  for (int p = 0; p < 3; ++p) {
    transfer.push_back(0x01);
    transfer.push_back(0x60);
    const int n = p < 2 ? 62 : 10;  // two full packets and a short one
    for (int i = 0; i < n; ++i) {
      transfer.push_back(static_cast<std::uint8_t>(p * 62 + i));
      expected.push_back(static_cast<std::uint8_t>(p * 62 + i));
    }
  }
  Bytes out;
  std::uint16_t status = 0;
  ftdi::strip_status_bytes(transfer, 64, out, &status);
  EXPECT_EQ(out, expected);
  EXPECT_EQ(status, 0x6001);
}

TEST(FtdiFraming, StatusOnlyPacketsCarryNoData) {
  Bytes out;
  ftdi::strip_status_bytes(Bytes{0x01, 0x60}, 64, out);
  EXPECT_TRUE(out.empty());
  ftdi::strip_status_bytes(Bytes{}, 64, out);
  EXPECT_TRUE(out.empty());
}

TEST(FtdiFraming, ATruncatedPacketIsAnError) {
  Bytes transfer(64, 0xaa);
  transfer.push_back(0x01);  // 65th byte: a packet of one byte
  Bytes out;
  EXPECT_THROW(ftdi::strip_status_bytes(transfer, 64, out), std::invalid_argument);
}

TEST(FtdiBaud, DivisorsOfTheCommonRates) {
  const auto d = ftdi::baud_divisor(115200);
  EXPECT_EQ(d.value, 0x001a);
  EXPECT_EQ(d.index, 0);
  EXPECT_NEAR(d.actual_baud, 115385, 1);
  EXPECT_EQ(ftdi::baud_divisor(9600).value, 0x4138);  // 312.5: 312 + 1/2
  EXPECT_EQ(ftdi::baud_divisor(3'000'000).value, 0);
  EXPECT_THROW(ftdi::baud_divisor(0), std::invalid_argument);
  EXPECT_THROW(ftdi::baud_divisor(10), std::invalid_argument);
}
