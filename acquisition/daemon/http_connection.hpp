#pragma once
// One client connection of the HTTP server, and what all of them share: the
// options, the request handler, the connection counts and the live set that
// stop() ends. The connection itself (http_connection.cpp) is a chain of
// asynchronous reads and writes on its own strand: it holds a thread only
// while bytes move, never while it waits for them.

#include <atomic>
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/thread_pool.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "http_exchange.hpp"
#include "pinhole/acquisition/daemon/http_server.hpp"

namespace pinhole::acquisition::daemon {

// Open connections, in all and per peer address; a slot is held for as long
// as its connection lives.
class ConnectionLimits {
 public:
  ConnectionLimits(std::size_t total, std::size_t per_client)
      : total_limit_(total), per_client_limit_(per_client) {}

  class Slot {
   public:
    Slot(ConnectionLimits& limits, std::string client)
        : limits_(&limits), client_(std::move(client)) {}
    Slot(Slot&& o) noexcept : limits_(o.limits_), client_(std::move(o.client_)) {
      o.limits_ = nullptr;
    }
    Slot& operator=(Slot&&) = delete;
    ~Slot() {
      if (limits_) limits_->release(client_);
    }

   private:
    ConnectionLimits* limits_;
    std::string client_;
  };

  // `client` "" counts toward the total only. Nothing, with `why` filled in, when over a limit.
  std::optional<Slot> admit(const std::string& client, std::string& why);

 private:
  void release(const std::string& client);
  std::mutex mutex_;
  std::size_t total_limit_, per_client_limit_;
  std::size_t total_ = 0;
  std::map<std::string, std::size_t> per_client_;
};

// What stop() needs of a connection: to end it soon, from any thread.
class LiveConnection {
 public:
  virtual ~LiveConnection() = default;
  virtual void shut_down() = 0;
};

struct ServerCore {
  HttpOptions options;
  // Answers a complete request: on a handler thread, or where it was read when quick() says so.
  std::function<void(HttpRequest&, HttpResponse&)> handle;
  std::function<bool(const HttpRequest&)> quick;
  // Whether the Authorization header's value lets a request in.
  std::function<bool(const std::string& authorization)> authorized;
  std::function<void(int status)> count_response;
  boost::asio::thread_pool* handlers = nullptr;
  std::atomic<bool> stopping{false};
  ConnectionLimits limits{options.max_connections, options.max_connections_per_client};

  explicit ServerCore(HttpOptions o) : options(std::move(o)) {}

  std::uint64_t add_live(std::weak_ptr<LiveConnection> c);
  void remove_live(std::uint64_t id);
  std::size_t live_count();
  void shut_down_all();

 private:
  std::mutex live_mutex_;
  std::uint64_t next_live_ = 0;
  std::map<std::uint64_t, std::weak_ptr<LiveConnection>> live_;
};

// Starts serving an accepted socket (bound to its own strand): with a slot a
// connection that reads requests, without one the 503 `refusal` and a close.
void launch_connection(boost::asio::ip::tcp::socket socket, ServerCore& core);
void launch_connection(boost::asio::local::stream_protocol::socket socket, ServerCore& core);

}  // namespace pinhole::acquisition::daemon
