#include "pinhole/acquisition/daemon/http_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <chrono>
#include <mutex>
#include <thread>

#include "api_routes.hpp"
#include "http_connection.hpp"
#include "http_reply.hpp"
#include "http_router.hpp"
#include "pinhole/acquisition/daemon/bearer_token.hpp"
#include "web_routes.hpp"

namespace pinhole::acquisition::daemon {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {
// How long stop() lets connections finish what they are sending.
constexpr std::chrono::milliseconds kStopGrace{2000};
// After a failed accept (out of file descriptors) the listener waits this long.
constexpr std::chrono::milliseconds kAcceptBackoff{50};

template <class Acceptor>
void accept_loop(Acceptor& acceptor, asio::io_context& io, ServerCore& core,
                 asio::steady_timer& backoff) {
  acceptor.async_accept(asio::make_strand(io),
                        [&acceptor, &io, &core, &backoff](error_code ec, auto socket) {
                          if (!acceptor.is_open() || core.stopping) return;
                          if (ec) {
                            spdlog::warn("accepting a connection failed: {}", ec.message());
                            backoff.expires_after(kAcceptBackoff);
                            backoff.async_wait([&acceptor, &io, &core, &backoff](error_code) {
                              accept_loop(acceptor, io, core, backoff);
                            });
                            return;
                          }
                          launch_connection(std::move(socket), core);
                          accept_loop(acceptor, io, core, backoff);
                        });
}
}  // namespace

struct HttpServer::Impl {
  ScanService& service;
  ServerCore core;
  std::mutex counts_mutex;
  ResponseCounts counts;
  ApiContext context;
  HttpRouter router;
  asio::io_context io;
  // The listeners, their timers and stop() on one strand: an accept completing
  // on one I/O thread never meets the close of its acceptor on the other.
  asio::strand<asio::io_context::executor_type> listening = asio::make_strand(io);
  asio::ip::tcp::acceptor tcp{listening};
  asio::local::stream_protocol::acceptor local{listening};
  asio::steady_timer backoff{listening};
  asio::steady_timer stop_timer{listening};
  std::chrono::steady_clock::time_point stop_deadline;
  int port = 0;
  // Last: joined (its handlers finished) before the io_context and the core go.
  asio::thread_pool handlers;

  Impl(ScanService& s, HttpOptions o)
      : service(s),
        core(std::move(o)),
        context{service, core.stopping,
                [this] {
                  std::lock_guard lock(counts_mutex);
                  return counts;
                }},
        handlers(static_cast<std::size_t>(std::max(1, core.options.handler_threads))) {
    core.handlers = &handlers;
    core.handle = [this](HttpRequest& req, HttpResponse& res) { router.dispatch(req, res); };
    core.quick = [this](const HttpRequest& req) { return router.is_quick(req.method, req.path); };
    core.authorized = [token = core.options.token](const std::string& authorization) {
      return !token || bearer_matches(authorization, *token);
    };
    core.count_response = [this](int status) {
      std::lock_guard lock(counts_mutex);
      ++counts[status];
    };
    install_api_routes(router, context);
    install_web_routes(router, core.options.web_dir);
  }

  ~Impl() {
    core.stopping = true;
    handlers.join();
  }

  // On the io_context: no new connections, every open one ends soon, then
  // serve() returns once they have (or the grace is over).
  void begin_stop() {
    error_code ignored;
    tcp.close(ignored);
    local.close(ignored);
    backoff.cancel();
    core.shut_down_all();
    stop_deadline = std::chrono::steady_clock::now() + kStopGrace;
    wait_for_connections();
  }

  void wait_for_connections() {
    if (core.live_count() == 0 || std::chrono::steady_clock::now() >= stop_deadline)
      return io.stop();
    stop_timer.expires_after(std::chrono::milliseconds(20));
    stop_timer.async_wait([this](error_code) { wait_for_connections(); });
  }
};

HttpServer::HttpServer(ScanService& service, HttpOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::bind(const ListenAddress& address) {
  if (!address.is_local_only() && !impl_->core.options.token) {
    throw std::runtime_error(fmt::format(
        "refusing to listen on {} without --token-file: it is reachable from other machines",
        address.to_string()));
  }
  error_code ec;
  if (address.is_unix) {
    std::error_code stale;
    std::filesystem::remove(address.socket_path, stale);  // a stale socket from an earlier run
    const asio::local::stream_protocol::endpoint endpoint(address.socket_path.string());
    impl_->local.open(endpoint.protocol(), ec);
    if (!ec) impl_->local.bind(endpoint, ec);
    if (!ec) impl_->local.listen(asio::socket_base::max_listen_connections, ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("cannot listen on {}: {}", address.to_string(), ec.message()));
    return;
  }
  asio::ip::tcp::resolver resolver(impl_->io);
  const auto found = resolver.resolve(address.host, std::to_string(address.port),
                                      asio::ip::tcp::resolver::passive, ec);
  if (ec || found.empty()) {
    throw std::runtime_error(fmt::format("cannot listen on {}: {}", address.to_string(),
                                         ec ? ec.message() : "no such address"));
  }
  const asio::ip::tcp::endpoint endpoint = found.begin()->endpoint();
  impl_->tcp.open(endpoint.protocol(), ec);
  if (!ec) impl_->tcp.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->tcp.bind(endpoint, ec);
  if (!ec) impl_->tcp.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error(fmt::format(
        "cannot listen on {} (in use, or not an address of this machine)", address.to_string()));
  }
  impl_->port = impl_->tcp.local_endpoint().port();
}

int HttpServer::port() const {
  return impl_->port;
}

void HttpServer::serve() {
  Impl& s = *impl_;
  if (s.core.stopping) return;
  asio::post(s.listening, [&s] {
    if (s.tcp.is_open()) accept_loop(s.tcp, s.io, s.core, s.backoff);
    if (s.local.is_open()) accept_loop(s.local, s.io, s.core, s.backoff);
  });
  std::vector<std::thread> more;
  for (int i = 1; i < s.core.options.io_threads; ++i) more.emplace_back([&s] { s.io.run(); });
  s.io.run();
  for (auto& t : more) t.join();
}

void HttpServer::stop() {
  if (impl_->core.stopping.exchange(true)) return;
  asio::post(impl_->listening, [impl = impl_.get()] { impl->begin_stop(); });
}

}  // namespace pinhole::acquisition::daemon
