// `pinhole watch ID`: follows a scan's event stream to its end, with a progress
// bar and the live measurements.
#include <unistd.h>

#include <cstdio>

#include "client_connection.hpp"
#include "commands.hpp"
#include "progress_printer.hpp"

namespace pinhole::cli {

int watch_scan(acquisition::daemon::DaemonClient& client, const std::string& id, bool quiet) {
  const bool terminal = isatty(STDERR_FILENO);
  ProgressPrinter printer(terminal);
  acquisition::ScanProgress progress;
  std::string state, reason;
  const auto reply = client.follow_events("/api/v1/scans/" + id + "/events", [&](const std::string& type,
                                                                                  const nlohmann::json& data) {
    if (type == "state") {
      state = data.value("state", "");
      reason = data.value("reason", "");
      progress.frames_planned = data["progress"].value("frames_planned", 0);
      progress.frames_done = data["progress"].value("frames_done", 0);
      progress.passes = data["progress"].value("passes", 1);
      if (!quiet && data.value("paused", false)) std::fprintf(stderr, "%s%s paused\n", terminal ? "\n" : "", id.c_str());
    } else if (type == "slice") {
      progress.frames_done = data.value("frames_done", 0);
      progress.frames_planned = data.value("frames_planned", 0);
      progress.pass = data.value("pass", 0);
      progress.scan_time_s = data.value("scan_time_s", 0.0);
      progress.live_volume_um3 = data.value("live_volume_um3", 0.0);
      progress.waiting_for_level = data.value("waiting_for_level", false);
      if (progress.frames_done > 0) {
        progress.eta_s = progress.scan_time_s / progress.frames_done * (progress.frames_planned - progress.frames_done);
      }
      if (!quiet) printer.update(progress);
    } else if (type == "measurement" && !quiet) {
      for (const auto& o : data["objects"]) {
        std::fprintf(stderr, "%s%s %s object %d: volume %.2f um3, area %.2f um2\n", terminal ? "\n" : "",
                     data.value("coarse", false) ? "coarse (pass 1)" : "final", data.value("channel", "").c_str(),
                     o.value("id", 0), o.value("volume_um3", 0.0), o.value("area_um2", 0.0));
      }
    } else if (type == "error" && !quiet) {
      std::fprintf(stderr, "%serror: %s\n", terminal ? "\n" : "", data.value("message", "").c_str());
    }
    return true;
  });
  if (!quiet) printer.done();
  if (reply.status != 200) return report_failure(reply, "watch " + id);
  if (state != "done" && state != "failed" && state != "cancelled") {
    std::fprintf(stderr, "pinhole: the event stream of %s ended while it was %s (daemon stopped?)\n", id.c_str(),
                 state.c_str());
    return kExitFailed;
  }
  std::printf("scan %s: %s%s%s\n", id.c_str(), state.c_str(), reason.empty() ? "" : " (", reason.empty() ? "" : (reason + ")").c_str());
  return state == "done" ? kExitOk : kExitFailed;
}

CLI::App* add_watch_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("watch", "follow a scan on the daemon: progress and live measurements");
  struct Args {
    std::string id;
    bool quiet = false;
    DaemonConnection connection;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("ID", args->id, "scan id")->required();
  cmd->add_flag("-q,--quiet", args->quiet, "only the final line");
  add_connection_options(*cmd, args->connection);
  cmd->callback([&action, args] {
    action = [args] {
      auto client = require_scan_id(args->connection, args->id);
      if (!client) return kExitBadInput;
      return watch_scan(*client, args->id, args->quiet);
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
