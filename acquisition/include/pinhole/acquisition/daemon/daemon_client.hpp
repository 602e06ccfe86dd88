#pragma once
// A client of pinholed's API, for the `pinhole submit/status/watch/cancel`
// commands and the tests: plain requests, and following an event stream.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace pinhole::acquisition::daemon {

inline constexpr const char* kDefaultDaemonUrl = "http://127.0.0.1:7878";

struct ClientReply {
  int status = 0;         // HTTP status; 0 when no answer came
  std::string body;
  std::string error;      // why there was no answer (connection refused, ...)
  nlohmann::json json() const;  // the body parsed, or {} when it is not JSON
  // The API's error message, or the transport error, for printing.
  std::string message() const;
};

class DaemonClient {
 public:
  // `url`: http://HOST:PORT or unix:/path/to/socket. Throws std::invalid_argument for others.
  explicit DaemonClient(const std::string& url, std::optional<std::string> token = std::nullopt);
  ~DaemonClient();
  DaemonClient(DaemonClient&&) noexcept;
  DaemonClient& operator=(DaemonClient&&) noexcept;

  ClientReply get(const std::string& path);
  ClientReply post(const std::string& path, const std::string& body, const std::string& content_type);

  // Reads the server-sent events at `path`, calling on_event for each until the
  // stream ends or on_event returns false. The reply holds the status (and the
  // body of an error answer).
  using EventHandler = std::function<bool(const std::string& type, const nlohmann::json& data)>;
  ClientReply follow_events(const std::string& path, const EventHandler& on_event);

  const std::string& url() const { return url_; }

 private:
  struct Impl;
  std::string url_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::acquisition::daemon
