// `pinhole cancel ID`: cancels a queued scan, or stops a running one at its next slice.
#include <cstdio>

#include "client_connection.hpp"
#include "commands.hpp"

namespace pinhole::cli {

CLI::App* add_cancel_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("cancel", "cancel a scan on the daemon");
  struct Args {
    std::string id;
    DaemonConnection connection;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("ID", args->id, "scan id (from `pinhole submit` or `pinhole status`)")->required();
  add_connection_options(*cmd, args->connection);
  cmd->callback([&action, args] {
    action = [args] {
      auto client = require_scan_id(args->connection, args->id);
      if (!client) return kExitBadInput;
      const auto reply = client->post("/api/v1/scans/" + args->id + "/cancel", "", "application/json");
      if (reply.status == 202) {
        std::printf("%s: stopping at the next slice boundary\n", args->id.c_str());
      } else if (reply.status == 200) {
        std::printf("%s: cancelled\n", args->id.c_str());
      } else {
        return report_failure(*client, reply, "cancel " + args->id);
      }
      return kExitOk;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
