#include "client_connection.hpp"

#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "pinhole/acquisition/daemon/bearer_token.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"

namespace pinhole::cli {

namespace {
std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value && *value ? value : fallback;
}
}  // namespace

acquisition::daemon::DaemonClient DaemonConnection::connect() const {
  const std::string u = url.empty() ? env_or("PINHOLE_DAEMON", acquisition::daemon::kDefaultDaemonUrl) : url;
  const std::string t = token_file.empty() ? env_or("PINHOLE_TOKEN_FILE", "") : token_file;
  std::optional<std::string> token;
  if (!t.empty()) token = acquisition::daemon::load_token_file(t);
  return acquisition::daemon::DaemonClient(u, token);
}

std::optional<acquisition::daemon::DaemonClient> require_scan_id(const DaemonConnection& connection,
                                                                  const std::string& id) {
  if (!acquisition::daemon::is_valid_scan_id(id)) {
    std::fprintf(stderr, "pinhole: '%s' is not a scan id\n", id.c_str());
    return std::nullopt;
  }
  return connection.connect();
}

void add_connection_options(CLI::App& command, DaemonConnection& connection) {
  command.add_option("--daemon", connection.url,
                     "pinholed URL: http://HOST:PORT or unix:PATH (default $PINHOLE_DAEMON, else " +
                         std::string(acquisition::daemon::kDefaultDaemonUrl) + ")");
  command.add_option("--token-file", connection.token_file, "file holding the daemon's token ($PINHOLE_TOKEN_FILE)");
}

int report_failure(const acquisition::daemon::ClientReply& reply, const std::string& what) {
  std::fprintf(stderr, "pinhole: %s: %s\n", what.c_str(), reply.message().c_str());
  return reply.status >= 400 && reply.status < 500 ? kExitBadInput : kExitFailed;
}

}  // namespace pinhole::cli
