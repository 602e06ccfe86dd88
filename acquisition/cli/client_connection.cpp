#include "client_connection.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "chondron_table.hpp"
#include "commands.hpp"
#include "result_table.hpp"
#include "warning_lines.hpp"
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

namespace {
// httplib names its errors by the enum's name ("Connection"): say what happened.
std::string transport_error(const std::string& error) {
  if (error == "Connection") return "could not connect (nothing listens there, or the host cannot be reached)";
  if (error == "ConnectionTimeout") return "could not connect within 5 s";
  if (error == "Read") return "the connection broke while the answer was read";
  if (error == "Write") return "the connection broke while the request was sent";
  return "transport error " + error;
}
}  // namespace

int report_failure(const acquisition::daemon::DaemonClient& client, const acquisition::daemon::ClientReply& reply,
                   const std::string& what) {
  if (reply.status == 0) {
    std::fprintf(stderr,
                 "pinhole: %s: no answer from pinholed at %s: %s; is pinholed running? Start it (pinholed "
                 "--hardware PROFILE.yaml) or give --daemon URL (or $PINHOLE_DAEMON)\n",
                 what.c_str(), client.url().c_str(), transport_error(reply.error).c_str());
    return kExitFailed;
  }
  std::fprintf(stderr, "pinhole: %s: %s\n", what.c_str(), reply.message().c_str());
  return reply.status >= 400 && reply.status < 500 ? kExitBadInput : kExitFailed;
}

int print_scan_results(acquisition::daemon::DaemonClient& client, const std::string& id) {
  const auto status = client.get("/api/v1/scans/" + id);
  if (status.status != 200) return report_failure(client, status, "status " + id);
  const nlohmann::json files = status.json().value("files", nlohmann::json::object());
  const std::filesystem::path folder = files.value("folder", "");
  for (const auto& [key, label] : {std::pair{"stack", "stack "}, std::pair{"report", "report"}}) {
    const std::string name = files.value(key, "");
    if (!name.empty()) std::printf("%s %s\n", label, (folder / name).string().c_str());
  }
  const auto report = client.get("/api/v1/scans/" + id + "/report");
  if (report.status != 200) return report_failure(client, report, "report of " + id);
  const nlohmann::json r = report.json();
  print_result_table(stdout, r);
  print_chondron_table(stdout, r);
  print_report_warnings(stdout, r);
  return kExitOk;
}

}  // namespace pinhole::cli
