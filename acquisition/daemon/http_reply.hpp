#pragma once
// JSON answers for the API: bodies, errors, and the error for a plan that does not parse.

#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition::daemon {

inline void reply_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", "application/json");
}

inline void reply_error(httplib::Response& res, int status, const std::string& message) {
  reply_json(res, status, {{"error", message}, {"status", status}});
}

// The same "source:line:col: key message" text the CLI prints, plus its parts.
inline void reply_config_error(httplib::Response& res, const drivers::ConfigError& e) {
  reply_json(res, 400, {{"error", e.what()}, {"status", 400}, {"source", e.source()}, {"line", e.line()},
                        {"column", e.column()}, {"key", e.key_path()}, {"message", e.message()}});
}

}  // namespace pinhole::acquisition::daemon
