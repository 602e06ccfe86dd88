#include "pinhole/acquisition/daemon/listen_address.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

bool ListenAddress::is_local_only() const {
  if (is_unix) return true;
  if (host == "localhost" || host == "::1") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  return false;
}

std::string ListenAddress::to_string() const {
  if (is_unix) return "unix:" + socket_path.string();
  return host.find(':') != std::string::npos ? fmt::format("[{}]:{}", host, port)
                                             : fmt::format("{}:{}", host, port);
}

ListenAddress parse_listen_address(const std::string& text) {
  ListenAddress address;
  if (text.rfind("unix:", 0) == 0) {
    address.is_unix = true;
    address.socket_path = text.substr(5);
    if (address.socket_path.empty()) throw std::invalid_argument("unix: needs a socket path");
    return address;
  }
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    throw std::invalid_argument(fmt::format("'{}' is not HOST:PORT or unix:PATH", text));
  }
  std::string host = text.substr(0, colon);
  if (host.front() == '[') {
    if (host.back() != ']') throw std::invalid_argument(fmt::format("'{}': unbalanced '[' in the host", text));
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string::npos) {
    throw std::invalid_argument(fmt::format("'{}': write an IPv6 host in brackets, [::1]:PORT", text));
  }
  const std::string port = text.substr(colon + 1);
  int value = -1;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || value < 0 || value > 65535) {
    throw std::invalid_argument(fmt::format("'{}': port must be 0..65535 (got '{}')", text, port));
  }
  if (host.empty()) throw std::invalid_argument(fmt::format("'{}' has no host", text));
  address.host = host;
  address.port = value;
  return address;
}

}  // namespace pinhole::acquisition::daemon
