#pragma once
// What the daemon client commands (submit, status, watch, cancel) share: the
// --daemon and --token-file options, and following a scan to its end.

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "pinhole/acquisition/daemon/daemon_client.hpp"

namespace pinhole::cli {

struct DaemonConnection {
  std::string url;         // --daemon, else $PINHOLE_DAEMON, else the local daemon
  std::string token_file;  // --token-file, else $PINHOLE_TOKEN_FILE

  acquisition::daemon::DaemonClient connect() const;
};

// The client for a command about scan `id`, once the id is known to be one (so
// no request carries a path-like id); nullopt, after saying why on stderr, when
// it is not: the command then exits kExitBadInput.
std::optional<acquisition::daemon::DaemonClient> require_scan_id(const DaemonConnection& connection,
                                                                  const std::string& id);

// Adds --daemon and --token-file to `command`.
void add_connection_options(CLI::App& command, DaemonConnection& connection);

// Follows scan `id`'s events: a progress bar (or lines) on stderr, each
// measurement as it arrives, a summary on stdout at the end. Returns the exit
// code: 0 when the scan is done, 1 when it failed or was cancelled.
int watch_scan(acquisition::daemon::DaemonClient& client, const std::string& id, bool quiet);

// Prints the API's error, or why `client`'s daemon did not answer and what to
// do about it, and returns the exit code for it (2 for a refused request).
int report_failure(const acquisition::daemon::DaemonClient& client, const acquisition::daemon::ClientReply& reply,
                   const std::string& what);

// After `submit --wait` or `watch` of a scan that is done: where its stack and
// report are, and its results as `pinhole scan` prints them.
int print_scan_results(acquisition::daemon::DaemonClient& client, const std::string& id);

}  // namespace pinhole::cli
