#include "progress_printer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

namespace pinhole::cli {

namespace {

constexpr auto kRedrawEvery = std::chrono::milliseconds(100);
constexpr int kBarWidth = 24;

double fraction_of(const acquisition::ScanProgress& p) {
  return p.frames_planned > 0 ? double(p.frames_done) / p.frames_planned : 1.0;
}

// Wall time left at the rate so far; unknown before the first frame.
std::string eta_text(const acquisition::ScanProgress& p, double elapsed_s) {
  if (p.frames_done <= 0) return "?";
  return duration_text(elapsed_s / p.frames_done * (p.frames_planned - p.frames_done));
}

}  // namespace

std::string duration_text(double seconds) {
  if (!(seconds >= 0)) seconds = 0;
  if (seconds < 10) return fmt::format("{:.1f} s", seconds);
  if (seconds < 60) return fmt::format("{:.0f} s", seconds);
  const long total = std::lround(seconds);
  if (total < 3600) return fmt::format("{}:{:02d}", total / 60, total % 60);
  return fmt::format("{}:{:02d}:{:02d}", total / 3600, (total / 60) % 60, total % 60);
}

ProgressPrinter::ProgressPrinter(bool terminal)
    : terminal_(terminal), start_(std::chrono::steady_clock::now()) {}

void ProgressPrinter::update(const acquisition::ScanProgress& p) {
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  last_ = p;
  if (terminal_) {
    const bool last_frame = p.frames_done >= p.frames_planned;
    if (last_frame || !last_draw_ || now - *last_draw_ >= kRedrawEvery) {
      draw(p, elapsed_s);
      last_draw_ = now;
    }
    return;
  }
  const int decile = static_cast<int>(fraction_of(p) * 10);
  if (decile != last_decile_ || p.pass != last_pass_) {
    line(p, elapsed_s);
    last_decile_ = decile;
    last_pass_ = p.pass;
  }
}

namespace {
std::string live_volume_text(const acquisition::ScanProgress& p,
                             const std::optional<double>& final_um3) {
  if (final_um3) return fmt::format("{:.1f} um3", *final_um3);
  // An auto iso has no level before its sample slices are in: no volume to show yet.
  if (p.waiting_for_level) return "waiting for the level";
  return fmt::format("{:.1f} um3", p.live_volume_um3);
}
}  // namespace

void ProgressPrinter::draw(const acquisition::ScanProgress& p, double elapsed_s) {
  const double fraction = fraction_of(p);
  std::string bar(static_cast<std::size_t>(fraction * kBarWidth), '#');
  bar.resize(kBarWidth, '.');
  // \033[K clears what a longer earlier line left to the right.
  std::fprintf(
      stderr,
      "\r[%s] %3d%%  slice %d/%d  pass %d/%d  channel %s  elapsed %s  ETA %s  live volume %s\033[K",
      bar.c_str(), static_cast<int>(fraction * 100), p.pass_slice + 1, p.slices_in_pass, p.pass + 1,
      p.passes, p.channel.c_str(), duration_text(elapsed_s).c_str(), eta_text(p, elapsed_s).c_str(),
      live_volume_text(p, final_volume_um3_).c_str());
  std::fflush(stderr);
  drew_ = true;
}

void ProgressPrinter::line(const acquisition::ScanProgress& p, double elapsed_s) {
  std::fprintf(stderr,
               "progress %d/%d frames (%d %%): slice %d of %d, pass %d of %d, channel %s; elapsed "
               "%s, ETA %s "
               "(instrument clock %s, ETA %s); live volume %s\n",
               p.frames_done, p.frames_planned, static_cast<int>(fraction_of(p) * 100),
               p.pass_slice + 1, p.slices_in_pass, p.pass + 1, p.passes, p.channel.c_str(),
               duration_text(elapsed_s).c_str(), eta_text(p, elapsed_s).c_str(),
               duration_text(p.scan_time_s).c_str(), duration_text(p.eta_s).c_str(),
               live_volume_text(p, final_volume_um3_).c_str());
}

void ProgressPrinter::final_volume(double volume_um3) {
  std::lock_guard lock(mutex_);
  final_volume_um3_ = volume_um3;
  if (terminal_ && drew_ && last_) {
    draw(*last_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
}

void ProgressPrinter::note(const std::string& text) {
  std::lock_guard lock(mutex_);
  // Over the bar's line (cleared), then the bar again below.
  std::fprintf(stderr, "%s%s\n", terminal_ && drew_ ? "\r\033[K" : "", text.c_str());
  if (terminal_ && drew_ && last_) {
    draw(*last_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
}

void ProgressPrinter::done() {
  std::lock_guard lock(mutex_);
  if (terminal_ && drew_) std::fputc('\n', stderr);
  drew_ = false;
}

}  // namespace pinhole::cli
