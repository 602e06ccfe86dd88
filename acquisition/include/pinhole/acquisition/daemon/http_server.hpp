#pragma once
// pinholed's HTTP side: the /api/v1 routes over TCP or a unix socket, with
// bearer-token auth and JSON errors, on an event-driven server (Boost.Beast):
// a connection holds no thread while it is idle, sends a half request or
// follows events, so none of them can keep control requests waiting.
//
// Limits, each answered at once: a body over max_body_bytes gets 413 in any
// transfer encoding (Content-Length, chunked, Expect: 100-continue) without
// being read; headers over 16 KiB get 431; a malformed request 400; a client
// past its connection limit 503. A request whose headers have not all arrived
// within header_timeout_s of the connection (or idle_timeout_s after the
// previous answer, on a kept-alive one) is closed; so is a body that takes
// longer than body_timeout_s, and a client that takes no bytes for
// write_timeout_s.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "pinhole/acquisition/daemon/listen_address.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"

namespace pinhole::acquisition::daemon {

struct HttpOptions {
  std::optional<std::string> token;          // when set, every request needs it
  std::size_t max_body_bytes = 1024 * 1024;  // larger requests get 413
  int handler_threads = 8;                   // run the routes; event followers hold none
  int io_threads = 2;                        // read and write every connection
  std::size_t max_connections = 1024;        // open at once, all clients together
  std::size_t max_connections_per_client =
      512;  // from one peer address (unix sockets: the total only)
  double header_timeout_s = 10;
  double idle_timeout_s = 5;
  double body_timeout_s = 30;
  double write_timeout_s = 30;
  // The live view's files (web_assets.hpp); empty: / answers 404 saying so.
  std::filesystem::path web_dir;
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
