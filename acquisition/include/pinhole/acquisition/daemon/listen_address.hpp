#pragma once
// Where pinholed listens: "HOST:PORT" (IPv4, "[IPv6]:PORT", "localhost:PORT")
// or "unix:/path/to/socket". Port 0 asks the kernel for a free port.

#include <filesystem>
#include <string>

namespace pinhole::acquisition::daemon {

struct ListenAddress {
  bool is_unix = false;
  std::string host;                 // without brackets for IPv6
  int port = 0;
  std::filesystem::path socket_path;

  // Loopback hosts (127.0.0.0/8, ::1, localhost) and unix sockets are reachable
  // only from this machine; anything else needs a token file.
  bool is_local_only() const;
  std::string to_string() const;
};

// Throws std::invalid_argument naming what is wrong with `text`.
ListenAddress parse_listen_address(const std::string& text);

}  // namespace pinhole::acquisition::daemon
