#pragma once
// JSON answers for the API: bodies, errors, and the error for a plan that does not parse.

#include <string>

#include <nlohmann/json.hpp>

#include "http_exchange.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition::daemon {

// Text that reaches a reply unchecked (a path, a key of a bad plan) cannot make
// the reply fail: bytes that are not UTF-8 become U+FFFD.
inline std::string json_text(const nlohmann::json& body) {
  return body.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

inline void reply_json(HttpResponse& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(json_text(body), "application/json");
}

inline void reply_error(HttpResponse& res, int status, const std::string& message) {
  reply_json(res, status, {{"error", message}, {"status", status}});
}

// The same "source:line:col: key message" text the CLI prints, plus its parts.
inline void reply_config_error(HttpResponse& res, const drivers::ConfigError& e) {
  reply_json(res, 400, {{"error", e.what()}, {"status", 400}, {"source", e.source()}, {"line", e.line()},
                        {"column", e.column()}, {"key", e.key_path()}, {"message", e.message()}});
}

}  // namespace pinhole::acquisition::daemon
