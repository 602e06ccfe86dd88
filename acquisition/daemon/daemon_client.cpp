#include "pinhole/acquisition/daemon/daemon_client.hpp"

#include <sys/socket.h>

#include <stdexcept>

#include <fmt/format.h>
#include <httplib.h>

namespace pinhole::acquisition::daemon {

struct DaemonClient::Impl {
  std::unique_ptr<httplib::Client> client;
  httplib::Headers headers;
};

namespace {
ClientReply reply_of(const httplib::Result& result) {
  ClientReply reply;
  if (!result) {
    reply.error = httplib::to_string(result.error());
    return reply;
  }
  reply.status = result->status;
  reply.body = result->body;
  return reply;
}

// Splits complete "field: value" blocks off `buffer`; keeps a partial block for later.
bool dispatch_events(std::string& buffer, const DaemonClient::EventHandler& on_event) {
  for (;;) {
    const std::size_t end = buffer.find("\n\n");
    if (end == std::string::npos) return true;
    const std::string block = buffer.substr(0, end);
    buffer.erase(0, end + 2);
    std::string type = "message", data;
    std::size_t start = 0;
    while (start <= block.size()) {
      std::size_t nl = block.find('\n', start);
      if (nl == std::string::npos) nl = block.size();
      const std::string line = block.substr(start, nl - start);
      start = nl + 1;
      if (line.rfind("event: ", 0) == 0) type = line.substr(7);
      else if (line.rfind("data: ", 0) == 0) data += line.substr(6);
    }
    if (data.empty()) continue;  // a keep-alive comment
    const nlohmann::json parsed = nlohmann::json::parse(data, nullptr, false);
    if (!on_event(type, parsed)) return false;
  }
}
}  // namespace

nlohmann::json ClientReply::json() const {
  nlohmann::json j = nlohmann::json::parse(body, nullptr, false);
  return j.is_discarded() ? nlohmann::json::object() : j;
}

std::string ClientReply::message() const {
  if (status == 0) return fmt::format("no answer from the daemon: {}", error);
  const nlohmann::json j = json();
  if (j.is_object() && j.contains("error") && j["error"].is_string()) return j["error"].get<std::string>();
  return fmt::format("HTTP {}", status);
}

DaemonClient::DaemonClient(const std::string& url, std::optional<std::string> token)
    : url_(url), impl_(std::make_unique<Impl>()) {
  if (url.rfind("unix:", 0) == 0) {
    impl_->client = std::make_unique<httplib::Client>(url.substr(5));
    impl_->client->set_address_family(AF_UNIX);
  } else if (url.rfind("http://", 0) == 0) {
    impl_->client = std::make_unique<httplib::Client>(url);
  } else {
    throw std::invalid_argument(fmt::format("daemon URL '{}' must be http://HOST:PORT or unix:PATH", url));
  }
  if (!impl_->client->is_valid()) throw std::invalid_argument(fmt::format("daemon URL '{}' is not usable", url));
  impl_->client->set_connection_timeout(5);
  impl_->client->set_read_timeout(30);  // longer than the daemon's 1 s event-stream heartbeat
  if (token) impl_->headers.emplace("Authorization", "Bearer " + *token);
}

DaemonClient::~DaemonClient() = default;
DaemonClient::DaemonClient(DaemonClient&&) noexcept = default;
DaemonClient& DaemonClient::operator=(DaemonClient&&) noexcept = default;

ClientReply DaemonClient::get(const std::string& path) { return reply_of(impl_->client->Get(path, impl_->headers)); }

ClientReply DaemonClient::post(const std::string& path, const std::string& body, const std::string& content_type) {
  return reply_of(impl_->client->Post(path, impl_->headers, body, content_type));
}

ClientReply DaemonClient::follow_events(const std::string& path, const EventHandler& on_event) {
  std::string buffer;
  std::string error_body;
  int status = 0;
  bool stopped_by_handler = false;
  auto result = impl_->client->Get(
      path, impl_->headers,
      [&](const httplib::Response& response) {
        status = response.status;
        return true;
      },
      [&](const char* data, std::size_t length) {
        if (status != 200) {
          error_body.append(data, length);
          return true;
        }
        buffer.append(data, length);
        if (!dispatch_events(buffer, on_event)) {
          stopped_by_handler = true;
          return false;
        }
        return true;
      });
  ClientReply reply;
  reply.status = status;
  reply.body = error_body;
  if (!result && !stopped_by_handler) {
    reply.error = httplib::to_string(result.error());
    if (status == 0) reply.status = 0;
  }
  return reply;
}

}  // namespace pinhole::acquisition::daemon
