#include "progress_printer.hpp"

#include <cstdio>
#include <string>

namespace pinhole::cli {

namespace {
// An auto iso has no level before its sample slices are in: no volume to show yet.
std::string live_volume_text(const acquisition::ScanProgress& p) {
  if (p.waiting_for_level) return "waiting for the level";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f um3", p.live_volume_um3);
  return text;
}
}  // namespace

void ProgressPrinter::update(const acquisition::ScanProgress& p) {
  const double fraction = p.frames_planned ? double(p.frames_done) / p.frames_planned : 1.0;
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r[%s] %3d%%  %d/%d frames  pass %d/%d  ETA %5.1f s  live volume %s ",
                 bar.c_str(), static_cast<int>(fraction * 100), p.frames_done, p.frames_planned,
                 p.pass + 1, p.passes, p.eta_s, live_volume_text(p).c_str());
    drew_ = true;
    return;
  }
  const int decile = static_cast<int>(fraction * 10);
  if (decile != last_decile_ || p.pass != last_pass_) {
    std::fprintf(stderr, "progress %d/%d frames, pass %d/%d, %.2f s, live volume %s\n",
                 p.frames_done, p.frames_planned, p.pass + 1, p.passes, p.scan_time_s,
                 live_volume_text(p).c_str());
    last_decile_ = decile;
    last_pass_ = p.pass;
  }
}

void ProgressPrinter::done() {
  if (terminal_ && drew_) std::fputc('\n', stderr);
}

}  // namespace pinhole::cli
