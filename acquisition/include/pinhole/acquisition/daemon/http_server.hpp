#pragma once
// pinholed's HTTP side: cpp-httplib serving the /api/v1 routes over TCP or a
// unix socket, with bearer-token auth, a request body limit and JSON errors.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "pinhole/acquisition/daemon/listen_address.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

struct HttpOptions {
  std::optional<std::string> token;          // when set, every request needs it
  std::size_t max_body_bytes = 1024 * 1024;  // larger requests get 413
  int threads = 64;                          // each event follower holds one while it follows
};

class HttpServer {
 public:
  HttpServer(ScanService& service, HttpOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Refuses (std::runtime_error) an address reachable from other machines when
  // there is no token, before binding; otherwise binds or throws.
  void bind(const ListenAddress& address);
  int port() const;  // the bound TCP port (after bind; 0 for unix sockets)

  // Serves until stop(). Blocks.
  void serve();
  // From any thread: ends event streams and makes serve() return.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::acquisition::daemon
