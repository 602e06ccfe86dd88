// `pinhole watch ID`: follows a scan's event stream to its end, with a progress
// bar and the live measurements.
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>

#include "client_connection.hpp"
#include "commands.hpp"
#include "progress_printer.hpp"

namespace pinhole::cli {

int watch_scan(acquisition::daemon::DaemonClient& client, const std::string& id, bool quiet) {
  ProgressPrinter printer(isatty(STDERR_FILENO));
  acquisition::ScanProgress progress;
  int channels = 1;
  std::string state, reason;
  const auto reply = client.follow_events("/api/v1/scans/" + id + "/events", [&](const std::string& type,
                                                                                  const nlohmann::json& data) {
    if (type == "state") {
      state = data.value("state", "");
      reason = data.value("reason", "");
      progress.frames_planned = data["progress"].value("frames_planned", 0);
      progress.frames_done = data["progress"].value("frames_done", 0);
      progress.passes = data["progress"].value("passes", 1);
      channels = std::max<int>(1, static_cast<int>(data.value("channels", nlohmann::json::array()).size()));
      if (!quiet && data.value("paused", false)) printer.note(id + " paused");
      // The scan's end carries the live volume's final number.
      if (!quiet && state == "done") printer.final_volume(data["progress"].value("live_volume_um3", 0.0));
    } else if (type == "slice") {
      progress.frames_done = data.value("frames_done", 0);
      progress.frames_planned = data.value("frames_planned", 0);
      progress.pass = data.value("pass", 0);
      progress.channel = data.value("channel", "");
      progress.pass_slice = data.value("pass_slice", 0);
      progress.slices_in_pass =
          acquisition::slices_in_pass(progress.frames_planned / channels, progress.passes, progress.pass);
      progress.scan_time_s = data.value("scan_time_s", 0.0);
      progress.live_volume_um3 = data.value("live_volume_um3", 0.0);
      progress.waiting_for_level = data.value("waiting_for_level", false);
      if (progress.frames_done > 0) {
        progress.eta_s = progress.scan_time_s / progress.frames_done * (progress.frames_planned - progress.frames_done);
      }
      if (!quiet) printer.update(progress);
    } else if (type == "measurement" && !quiet) {
      for (const auto& o : data["objects"]) {
        printer.note(fmt::format("{} {} object {}: volume {:.2f} um3, area {:.2f} um2",
                                 data.value("coarse", false) ? "coarse (pass 1)" : "final", data.value("channel", ""),
                                 o.value("id", 0), o.value("volume_um3", 0.0), o.value("area_um2", 0.0)));
      }
    } else if (type == "error" && !quiet) {
      printer.note("error: " + data.value("message", ""));
    }
    return true;
  });
  if (!quiet) printer.done();
  if (reply.status != 200) return report_failure(client, reply, "watch " + id);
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
      const int code = watch_scan(*client, args->id, args->quiet);
      return code == kExitOk ? print_scan_results(*client, args->id) : code;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
