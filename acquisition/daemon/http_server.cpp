#include "pinhole/acquisition/daemon/http_server.hpp"

#include <sys/socket.h>

#include <atomic>
#include <mutex>

#include <fmt/format.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "api_routes.hpp"
#include "http_reply.hpp"
#include "pinhole/acquisition/daemon/bearer_token.hpp"

namespace pinhole::acquisition::daemon {

struct HttpServer::Impl {
  ScanService& service;
  HttpOptions options;
  httplib::Server server;
  std::atomic<bool> stopping{false};
  std::mutex counts_mutex;
  ResponseCounts counts;
  ApiContext context{service, stopping, [this] {
                       std::lock_guard lock(counts_mutex);
                       return counts;
                     }};
  int port = 0;

  Impl(ScanService& s, HttpOptions o) : service(s), options(std::move(o)) {
    const int threads = options.threads;
    server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_keep_alive_timeout(2);  // idle keep-alive connections hold a thread, and delay stop()
    server.set_read_timeout(10);

    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!options.token || bearer_matches(req.get_header_value("Authorization"), *options.token)) {
        return httplib::Server::HandlerResponse::Unhandled;
      }
      res.set_header("WWW-Authenticate", "Bearer realm=\"pinholed\"");
      res.set_header("Connection", "close");  // the body, if any, was not read
      reply_error(res, 401, req.has_header("Authorization") ? "wrong token" : "needs Authorization: Bearer <token>");
      return httplib::Server::HandlerResponse::Handled;
    });
    // Errors httplib answers itself (unknown path, 413, bad request line) get a JSON body too.
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      if (res.status == 404) reply_error(res, 404, fmt::format("no such endpoint: {} {}", req.method, req.path));
      else if (res.status == 413) reply_error(res, 413, fmt::format("request body larger than {} bytes", options.max_body_bytes));
      else if (res.status == 400) reply_error(res, 400, "malformed HTTP request");
      else reply_error(res, res.status, fmt::format("HTTP error {}", res.status));
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
      try {
        std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        reply_error(res, 500, e.what());
      } catch (...) {
        reply_error(res, 500, "unknown error");
      }
    });
    server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
      {
        std::lock_guard lock(counts_mutex);
        ++counts[res.status];
      }
      spdlog::debug("{} {} {} -> {}", req.remote_addr, req.method, req.path, res.status);
    });
    install_api_routes(server, context);
  }
};

HttpServer::HttpServer(ScanService& service, HttpOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {}

HttpServer::~HttpServer() { stop(); }

void HttpServer::bind(const ListenAddress& address) {
  if (!address.is_local_only() && !impl_->options.token) {
    throw std::runtime_error(fmt::format(
        "refusing to listen on {} without --token-file: it is reachable from other machines", address.to_string()));
  }
  if (address.is_unix) {
    std::error_code ec;
    std::filesystem::remove(address.socket_path, ec);  // a stale socket from an earlier run
    impl_->server.set_address_family(AF_UNIX);
    if (!impl_->server.bind_to_port(address.socket_path.string(), 80)) {
      throw std::runtime_error(fmt::format("cannot listen on {}", address.to_string()));
    }
    return;
  }
  if (address.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(address.host);
    if (impl_->port <= 0) throw std::runtime_error(fmt::format("cannot listen on {}", address.to_string()));
  } else {
    if (!impl_->server.bind_to_port(address.host, address.port)) {
      throw std::runtime_error(fmt::format("cannot listen on {} (in use, or not an address of this machine)",
                                           address.to_string()));
    }
    impl_->port = address.port;
  }
}

int HttpServer::port() const { return impl_->port; }

void HttpServer::serve() { impl_->server.listen_after_bind(); }

void HttpServer::stop() {
  impl_->stopping = true;
  impl_->server.stop();
}

}  // namespace pinhole::acquisition::daemon
