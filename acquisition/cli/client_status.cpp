// `pinhole status [ID]`: the daemon's scans as a table, or one scan in detail.
#include <cstdio>
#include <utility>

#include "client_connection.hpp"
#include "commands.hpp"

namespace pinhole::cli {

namespace {
using nlohmann::json;

std::string progress_text(const json& s) {
  const json& p = s["progress"];
  return std::to_string(p.value("frames_done", 0)) + "/" + std::to_string(p.value("frames_planned", 0));
}

void print_table(const json& scans) {
  std::printf("%-40s %-10s %-10s %s\n", "id", "state", "frames", "reason");
  for (const json& s : scans) {
    std::string state = s.value("state", "");
    if (s.value("paused", false)) state += "*";
    std::printf("%-40s %-10s %-10s %s\n", s.value("id", "").c_str(), state.c_str(), progress_text(s).c_str(),
                s.value("reason", "").c_str());
  }
}

void print_detail(const json& s) {
  std::printf("scan      %s (plan %s)\nstate     %s%s\n", s.value("id", "").c_str(), s.value("plan", "").c_str(),
              s.value("state", "").c_str(), s.value("paused", false) ? " (paused)" : "");
  if (!s.value("reason", "").empty()) std::printf("reason    %s\n", s.value("reason", "").c_str());
  std::printf("frames    %s, live volume %.2f um3\n", progress_text(s).c_str(),
              s["progress"].value("live_volume_um3", 0.0));
  for (const auto& [key, label] : {std::pair{"submitted_at", "submitted"}, std::pair{"started_at", "started"},
                                   std::pair{"finished_at", "finished"}}) {
    if (!s.value(key, "").empty()) std::printf("%-9s %s\n", label, s.value(key, "").c_str());
  }
  for (const auto& [channel, m] : s["measurements"].items()) {
    for (const char* kind : {"coarse", "final"}) {
      if (!m.contains(kind)) continue;
      for (const json& o : m[kind]["objects"]) {
        std::printf("%-6s %-5s object %d: volume %.2f um3, area %.2f um2\n", kind, channel.c_str(), o.value("id", 0),
                    o.value("volume_um3", 0.0), o.value("area_um2", 0.0));
      }
    }
  }
  const json& f = s["files"];
  for (const char* k : {"stack", "report", "partial_stack"}) {
    if (!f.value(k, "").empty()) std::printf("%-9s %s\n", k, f.value(k, "").c_str());
  }
}
}  // namespace

CLI::App* add_status_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("status", "list the daemon's scans, or show one");
  struct Args {
    std::string id;
    bool json_out = false;
    int page_size = 1000;
    DaemonConnection connection;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("ID", args->id, "scan id; without it, every scan");
  cmd->add_flag("--json", args->json_out, "print the API's JSON");
  cmd->add_option("--page-size", args->page_size, "scans asked for per request while listing")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  add_connection_options(*cmd, args->connection);
  cmd->callback([&action, args] {
    action = [args] {
      // Without an id it lists every scan.
      auto client = args->id.empty() ? std::optional(args->connection.connect())
                                     : require_scan_id(args->connection, args->id);
      if (!client) return kExitBadInput;
      if (!args->id.empty()) {
        const auto reply = client->get("/api/v1/scans/" + args->id);
        if (reply.status != 200) return report_failure(*client, reply, "status");
        if (args->json_out) std::printf("%s\n", reply.json().dump(2).c_str());
        else print_detail(reply.json());
        return kExitOk;
      }
      // The list is paged: follow `next` to the end.
      json scans = json::array();
      for (std::string path = "/api/v1/scans?limit=" + std::to_string(args->page_size); !path.empty();) {
        const auto reply = client->get(path);
        if (reply.status != 200) return report_failure(*client, reply, "status");
        const json page = reply.json();
        for (const json& s : page["scans"]) scans.push_back(s);
        path = page["next"].is_string() ? page["next"].get<std::string>() : "";
      }
      if (args->json_out) std::printf("%s\n", json{{"scans", scans}, {"total", scans.size()}}.dump(2).c_str());
      else print_table(scans);
      return kExitOk;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
