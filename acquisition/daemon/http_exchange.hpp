#pragma once
// One HTTP request as the API's handlers see it, and the response they fill
// in: independent of the server that parsed the bytes, so the routes can be
// read (and tested) without it.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pinhole::acquisition::daemon {

using HeaderList = std::vector<std::pair<std::string, std::string>>;

// Case-insensitive lookup, as HTTP field names are.
std::string header_value(const HeaderList& headers, std::string_view name);
bool has_header(const HeaderList& headers, std::string_view name);

struct HttpRequest {
  std::string method;
  std::string path;                                // percent-decoded, without the query
  std::multimap<std::string, std::string> params;  // the query, decoded
  HeaderList headers;
  std::string body;
  std::string remote;                // the peer's address ("unix" on a unix socket)
  std::vector<std::string> matches;  // the route's captures; [0] is the whole path

  std::string header(std::string_view name) const { return header_value(headers, name); }
  bool has_header(std::string_view name) const { return daemon::has_header(headers, name); }
  bool has_param(const std::string& name) const { return params.count(name) > 0; }
  std::string param(const std::string& name) const {
    const auto it = params.find(name);
    return it == params.end() ? "" : it->second;
  }
};

// A response body made while it is sent: a file read piece by piece, or an
// event stream that lasts as long as its scan.
class BodySource {
 public:
  virtual ~BodySource() = default;

  struct Piece {
    std::string data;
    bool last = false;  // nothing follows `data`
  };
  // Never blocks. Empty data and not last: nothing yet; the server then calls
  // wait_for_more() and asks again when woken or after quiet_interval().
  virtual Piece next() = 0;
  // Calls `wake` once, from any thread, when next() may have more. A source
  // that never runs dry (a file) need not keep it.
  virtual void wait_for_more(std::function<void()> wake) = 0;
  virtual std::chrono::milliseconds quiet_interval() const {
    return std::chrono::milliseconds(1000);
  }
  // Sent as Content-Length when known; otherwise the body is chunked.
  virtual std::optional<std::uint64_t> length() const { return std::nullopt; }
};

struct HttpResponse {
  int status = 200;
  HeaderList headers;
  std::string body;
  std::string content_type;
  std::shared_ptr<BodySource> source;  // when set, the body comes from it instead
  bool close = false;                  // the connection closes after this response

  void set_header(std::string name, std::string value) {
    headers.emplace_back(std::move(name), std::move(value));
  }
  void set_content(std::string text, std::string type) {
    body = std::move(text);
    content_type = std::move(type);
  }
  std::string header(std::string_view name) const { return header_value(headers, name); }
};

using HttpHandler = std::function<void(const HttpRequest&, HttpResponse&)>;

}  // namespace pinhole::acquisition::daemon
