#include "pinhole/acquisition/daemon/listen_address.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace pinhole::acquisition::daemon {
namespace {

TEST(ListenAddress, ParsesHostPortAndUnixSockets) {
  const ListenAddress v4 = parse_listen_address("127.0.0.1:7878");
  EXPECT_EQ(v4.host, "127.0.0.1");
  EXPECT_EQ(v4.port, 7878);
  const ListenAddress v6 = parse_listen_address("[::1]:0");
  EXPECT_EQ(v6.host, "::1");
  EXPECT_EQ(v6.port, 0);
  EXPECT_EQ(v6.to_string(), "[::1]:0");
  const ListenAddress unix_socket = parse_listen_address("unix:/run/pinholed.sock");
  EXPECT_TRUE(unix_socket.is_unix);
  EXPECT_EQ(unix_socket.socket_path, "/run/pinholed.sock");
}

TEST(ListenAddress, KnowsWhatOnlyThisMachineReaches) {
  for (const char* local : {"127.0.0.1:1", "127.1.2.3:1", "localhost:1", "[::1]:1", "unix:/tmp/s"}) {
    EXPECT_TRUE(parse_listen_address(local).is_local_only()) << local;
  }
  for (const char* open : {"0.0.0.0:1", "192.168.1.5:1", "[::]:1", "example.org:1", "128.0.0.1:1"}) {
    EXPECT_FALSE(parse_listen_address(open).is_local_only()) << open;
  }
}

TEST(ListenAddress, RefusesMalformedText) {
  for (const char* bad : {"", "7878", ":7878", "host:", "host:65536", "host:-1", "host:12ab", "::1:80", "[::1:80",
                          "unix:"}) {
    EXPECT_THROW(parse_listen_address(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
