#include "http_connection.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>

#include "http_reply.hpp"
#include "pinhole/acquisition/daemon/web_assets.hpp"
#include "pinhole/drivers/utf8_text.hpp"
#include "request_target.hpp"

namespace pinhole::acquisition::daemon {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using boost::system::error_code;

namespace {

constexpr std::uint32_t kHeaderLimit = 16 * 1024;
// After a refusal the rest of the request is read and dropped for a moment, so
// the client reads the answer instead of a reset; no longer, and no more.
constexpr std::size_t kDrainBytes = 4 * 1024 * 1024;
constexpr std::chrono::milliseconds kDrainTime{500};
const std::string kContinue = "HTTP/1.1 100 Continue\r\n\r\n";

std::chrono::steady_clock::duration after(double seconds) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(seconds));
}

// The peer went away or took too long: nothing to answer.
bool is_disconnect(const error_code& ec) {
  return ec == http::error::end_of_stream || ec == http::error::partial_message ||
         ec == beast::error::timeout || ec == asio::error::eof ||
         ec == asio::error::operation_aborted || ec == asio::error::connection_reset ||
         ec == asio::error::broken_pipe;
}

template <class Message>
void fill_header(Message& m, const HttpResponse& res) {
  if (!res.content_type.empty()) m.set(http::field::content_type, res.content_type);
  for (const auto& [name, value] : res.headers) m.insert(name, value);
}

template <class Protocol>
class Connection : public LiveConnection,
                   public std::enable_shared_from_this<Connection<Protocol>> {
 public:
  using Stream = beast::basic_stream<Protocol, asio::any_io_executor, beast::unlimited_rate_policy>;

  Connection(typename Protocol::socket socket, ServerCore& core,
             std::optional<ConnectionLimits::Slot> slot, std::string remote)
      : stream_(std::move(socket)),
        timer_(stream_.get_executor()),
        core_(core),
        slot_(std::move(slot)),
        remote_(std::move(remote)) {}
  ~Connection() override {
    if (live_id_) core_.remove_live(*live_id_);
  }

  // `refusal` non-empty: answer 503 with it and close, reading no request.
  void start(std::string refusal) {
    live_id_ = core_.add_live(this->weak_from_this());
    asio::dispatch(stream_.get_executor(),
                   [self = this->shared_from_this(), refusal = std::move(refusal)]() mutable {
                     if (!refusal.empty()) return self->refuse(503, refusal);
                     self->read_header();
                   });
  }

  void shut_down() override {
    asio::post(stream_.get_executor(), [self = this->shared_from_this()] {
      if (self->waiting_for_request_) return self->close();  // idle or half-sent: nothing to finish
      self->timer_.cancel();  // a waiting stream asks its source again, which ends when stopping
    });
  }

 private:
  void read_header() {
    if (core_.stopping) return close();
    parser_.emplace();
    parser_->header_limit(kHeaderLimit);
    parser_->body_limit(core_.options.max_body_bytes);
    stream_.expires_after(
        after(served_ == 0 ? core_.options.header_timeout_s : core_.options.idle_timeout_s));
    waiting_for_request_ = true;
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = this->shared_from_this()](error_code ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(const error_code& ec) {
    waiting_for_request_ = false;
    if (ec == http::error::body_limit) return refuse(413, too_large());
    if (ec == http::error::header_limit)
      return refuse(431, fmt::format("request header larger than {} bytes", kHeaderLimit));
    if (ec && (is_disconnect(ec) || core_.stopping)) return close();
    if (ec) return refuse(400, fmt::format("malformed HTTP request: {}", ec.message()));
    const auto& req = parser_->get();
    if (!is_page_request(req.method_string(), req.target()) &&
        !core_.authorized(std::string(req[http::field::authorization]))) {
      return refuse(401,
                    req.count(http::field::authorization) ? "wrong token"
                                                          : "needs Authorization: Bearer <token>",
                    true);
    }
    if (req.count(http::field::transfer_encoding) && !parser_->chunked()) {
      // A body whose end only the closing connection would tell: refused, not taken as no body.
      return refuse(
          400,
          fmt::format("Transfer-Encoding {} is not supported: send the body with a Content-Length "
                      "or chunked",
                      drivers::printable_text(req[http::field::transfer_encoding])));
    }
    if (parser_->is_done()) return dispatch();
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      // Only now, with the length known to fit and the client let in, is the body asked for.
      stream_.expires_after(after(core_.options.write_timeout_s));
      asio::async_write(stream_, asio::buffer(kContinue),
                        [self = this->shared_from_this()](error_code e, std::size_t) {
                          if (e) return self->close();
                          self->read_body();
                        });
      return;
    }
    read_body();
  }

  void read_body() {
    stream_.expires_after(after(core_.options.body_timeout_s));
    http::async_read(
        stream_, buffer_, *parser_, [self = this->shared_from_this()](error_code ec, std::size_t) {
          if (ec == http::error::body_limit) return self->refuse(413, self->too_large());
          if (ec == beast::error::timeout) {
            return self->refuse(408, fmt::format("the request body did not arrive within {} s",
                                                 self->core_.options.body_timeout_s));
          }
          if (ec && (is_disconnect(ec) || self->core_.stopping)) return self->close();
          if (ec)
            return self->refuse(400, fmt::format("malformed HTTP request body: {}", ec.message()));
          self->dispatch();
        });
  }

  std::string too_large() const {
    return fmt::format("request body larger than {} bytes", core_.options.max_body_bytes);
  }

  void dispatch() {
    stream_.expires_never();
    auto message = parser_->release();
    parser_.reset();
    keep_alive_ = message.keep_alive();
    auto request = std::make_shared<HttpRequest>();
    request->method = std::string(message.method_string());
    split_target(message.target(), request->path, request->params);
    for (const auto& field : message)
      request->headers.emplace_back(field.name_string(), field.value());
    request->body = std::move(message.body());
    request->remote = remote_;
    if (core_.quick(*request)) return respond(answer(*request));
    asio::post(*core_.handlers, [self = this->shared_from_this(), request] {
      auto response = std::make_shared<HttpResponse>(self->answer(*request));
      asio::post(self->stream_.get_executor(),
                 [self, response] { self->respond(std::move(*response)); });
    });
  }

  HttpResponse answer(HttpRequest& request) const {
    HttpResponse response;
    try {
      core_.handle(request, response);
    } catch (const std::exception& e) {
      spdlog::error("{} {}: {}", request.method, drivers::printable_text(request.path), e.what());
      response = HttpResponse{};
      reply_error(response, 500, "internal error in pinholed (its log says what)");
    }
    spdlog::debug("{} {} {} -> {}", request.remote, request.method,
                  drivers::printable_text(request.path), response.status);
    return response;
  }

  void respond(HttpResponse res) {
    core_.count_response(res.status);
    const bool keep = keep_alive_ && !res.close && !core_.stopping;
    if (res.source) return start_body(std::move(res), keep);
    auto message = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(res.status), 11);
    fill_header(*message, res);
    message->body() = std::move(res.body);
    message->keep_alive(keep);
    message->prepare_payload();
    stream_.expires_after(after(core_.options.write_timeout_s));
    http::async_write(stream_, *message,
                      [self = this->shared_from_this(), message, keep](error_code ec, std::size_t) {
                        if (ec || !keep) return self->close();
                        self->next_request();
                      });
  }

  void next_request() {
    ++served_;
    read_header();
  }

  // A body from a source: the header first, then each piece as the source has it.
  void start_body(HttpResponse res, bool keep) {
    source_ = std::move(res.source);
    keep_after_body_ = keep;
    const auto length = source_->length();
    chunked_ = !length;
    auto header = std::make_shared<http::response<http::empty_body>>(
        static_cast<http::status>(res.status), 11);
    fill_header(*header, res);
    if (length)
      header->content_length(*length);
    else
      header->chunked(true);
    header->keep_alive(keep);
    auto serializer = std::make_shared<http::response_serializer<http::empty_body>>(*header);
    stream_.expires_after(after(core_.options.write_timeout_s));
    http::async_write_header(
        stream_, *serializer,
        [self = this->shared_from_this(), header, serializer](error_code ec, std::size_t) {
          if (ec) return self->close();
          self->pump();
        });
  }

  void pump() {
    if (!source_) return;
    BodySource::Piece piece;
    try {
      piece = source_->next();
    } catch (const std::exception& e) {
      spdlog::warn("{}: response body ended early: {}", remote_, e.what());
      return close();  // the client sees a truncated body, not a complete wrong one
    }
    if (piece.data.empty() && !piece.last) return wait_for_source();
    out_.clear();
    if (!chunked_) {
      out_ = std::move(piece.data);
    } else {
      if (!piece.data.empty()) out_ = fmt::format("{:x}\r\n{}\r\n", piece.data.size(), piece.data);
      if (piece.last) out_ += "0\r\n\r\n";
    }
    stream_.expires_after(after(core_.options.write_timeout_s));
    asio::async_write(
        stream_, asio::buffer(out_),
        [self = this->shared_from_this(), last = piece.last](error_code ec, std::size_t) {
          if (ec) return self->close();
          if (!last) return self->pump();
          self->source_.reset();
          if (!self->keep_after_body_ || self->core_.stopping) return self->close();
          self->next_request();
        });
  }

  // Until the source wakes the connection, or its quiet interval passes.
  void wait_for_source() {
    source_->wait_for_more([weak = this->weak_from_this()] {
      if (auto self = weak.lock())
        asio::post(self->stream_.get_executor(), [self] { self->timer_.cancel(); });
    });
    timer_.expires_after(source_->quiet_interval());
    timer_.async_wait([self = this->shared_from_this()](error_code) { self->pump(); });
  }

  void refuse(int status, const std::string& message, bool challenge = false) {
    core_.count_response(status);
    auto m =
        std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), 11);
    m->set(http::field::content_type, "application/json");
    if (challenge) m->set(http::field::www_authenticate, "Bearer realm=\"pinholed\"");
    m->body() = json_text({{"error", message}, {"status", status}});
    m->keep_alive(false);
    m->prepare_payload();
    stream_.expires_after(after(core_.options.write_timeout_s));
    http::async_write(stream_, *m,
                      [self = this->shared_from_this(), m](error_code ec, std::size_t) {
                        if (ec) return self->close();
                        self->drain();
                      });
  }

  void drain() {
    error_code ignored;
    stream_.socket().shutdown(asio::socket_base::shutdown_send, ignored);
    stream_.expires_after(kDrainTime);
    drain_more();
  }

  void drain_more() {
    stream_.async_read_some(asio::buffer(discard_),
                            [self = this->shared_from_this()](error_code ec, std::size_t n) {
                              self->drained_ += n;
                              if (ec || self->drained_ > kDrainBytes) return self->close();
                              self->drain_more();
                            });
  }

  void close() {
    error_code ignored;
    timer_.cancel();
    source_.reset();
    stream_.socket().shutdown(asio::socket_base::shutdown_both, ignored);
    stream_.close();
  }

  Stream stream_;
  asio::steady_timer timer_;
  ServerCore& core_;
  std::optional<ConnectionLimits::Slot> slot_;
  std::string remote_;
  std::optional<std::uint64_t> live_id_;
  beast::flat_buffer buffer_{8192};
  std::optional<http::request_parser<http::string_body>> parser_;
  bool waiting_for_request_ = false;
  bool keep_alive_ = false;
  std::uint64_t served_ = 0;
  std::shared_ptr<BodySource> source_;
  bool chunked_ = false;
  bool keep_after_body_ = false;
  std::string out_;
  std::array<char, 16384> discard_{};
  std::size_t drained_ = 0;
};

template <class Protocol>
void launch(typename Protocol::socket socket, ServerCore& core, const std::string& client,
            std::string remote) {
  std::string why;
  std::optional<ConnectionLimits::Slot> slot = core.limits.admit(client, why);
  const bool admitted = slot.has_value();
  auto connection = std::make_shared<Connection<Protocol>>(std::move(socket), core, std::move(slot),
                                                           std::move(remote));
  connection->start(admitted ? "" : why);
}

}  // namespace

std::optional<ConnectionLimits::Slot> ConnectionLimits::admit(const std::string& client,
                                                              std::string& why) {
  std::lock_guard lock(mutex_);
  if (total_ >= total_limit_) {
    why = fmt::format("pinholed has {} connections open, its limit; try again later", total_);
    return std::nullopt;
  }
  if (!client.empty() && per_client_[client] >= per_client_limit_) {
    why = fmt::format(
        "{} has {} connections open, the limit for one client; close some and try again", client,
        per_client_[client]);
    return std::nullopt;
  }
  ++total_;
  if (!client.empty()) ++per_client_[client];
  return Slot(*this, client);
}

void ConnectionLimits::release(const std::string& client) {
  std::lock_guard lock(mutex_);
  --total_;
  if (client.empty()) return;
  const auto it = per_client_.find(client);
  if (it != per_client_.end() && --it->second == 0) per_client_.erase(it);
}

std::uint64_t ServerCore::add_live(std::weak_ptr<LiveConnection> c) {
  std::lock_guard lock(live_mutex_);
  live_.emplace(next_live_, std::move(c));
  return next_live_++;
}

void ServerCore::remove_live(std::uint64_t id) {
  std::lock_guard lock(live_mutex_);
  live_.erase(id);
}

std::size_t ServerCore::live_count() {
  std::lock_guard lock(live_mutex_);
  return live_.size();
}

void ServerCore::shut_down_all() {
  std::vector<std::shared_ptr<LiveConnection>> live;
  {
    std::lock_guard lock(live_mutex_);
    for (const auto& [id, weak] : live_) {
      if (auto c = weak.lock()) live.push_back(std::move(c));
    }
  }
  for (const auto& c : live) c->shut_down();
}

void launch_connection(asio::ip::tcp::socket socket, ServerCore& core) {
  error_code ec;
  const auto peer = socket.remote_endpoint(ec);
  const std::string address = ec ? "unknown" : peer.address().to_string();
  socket.set_option(asio::ip::tcp::no_delay(true), ec);  // an answer goes out whole, at once
  launch<asio::ip::tcp>(std::move(socket), core, address, address);
}

void launch_connection(asio::local::stream_protocol::socket socket, ServerCore& core) {
  launch<asio::local::stream_protocol>(std::move(socket), core, "", "unix");
}

}  // namespace pinhole::acquisition::daemon
