// `pinhole submit PLAN.yaml [--wait]`: queues a plan on pinholed and prints its id
// (a series: one id per line, one per entry).
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "client_connection.hpp"
#include "commands.hpp"

namespace pinhole::cli {

CLI::App* add_submit_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("submit", "queue a scan plan on the daemon (pinholed)");
  struct Args {
    std::string plan;
    bool wait = false;
    bool quiet = false;
    DaemonConnection connection;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PLAN", args->plan, "scan plan (YAML or JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--wait", args->wait, "follow the scan to its end, like `pinhole watch`");
  cmd->add_flag("-q,--quiet", args->quiet, "with --wait: no progress output");
  add_connection_options(*cmd, args->connection);
  cmd->callback([&action, args] {
    action = [args] {
      std::ifstream in(args->plan, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      auto client = args->connection.connect();
      const auto reply = client.post("/api/v1/scans", text.str(), "application/yaml");
      if (reply.status != 201) {
        // The daemon names the request body; say which file that was.
        if (reply.status == 400) std::fprintf(stderr, "pinhole: %s was refused:\n", args->plan.c_str());
        return report_failure(client, reply, "submit");
      }
      // A series (a plan with a `scans:` list) is queued as one scan per entry.
      const nlohmann::json body = reply.json();
      std::vector<std::string> ids;
      // (A single scan's status carries "series": null.)
      if (!body.contains("id") && body.contains("series") && body["series"].is_object()) {
        for (const auto& id : body["series"]["scans"]) ids.push_back(id.get<std::string>());
      } else {
        ids.push_back(body.value("id", ""));
      }
      for (const std::string& id : ids) std::printf("%s\n", id.c_str());
      std::fflush(stdout);
      if (!args->wait) return kExitOk;
      int worst = kExitOk;  // every scan followed, in order; the first failure's code
      for (const std::string& id : ids) {
        int code = watch_scan(client, id, args->quiet);
        // Where it is and what it measured, as `pinhole scan` ends.
        if (code == kExitOk) code = print_scan_results(client, id);
        if (worst == kExitOk) worst = code;
      }
      return worst;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
