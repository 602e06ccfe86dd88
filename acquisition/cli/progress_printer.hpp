#pragma once
// Scan progress on stderr. On a terminal a bar redrawn in place (at most ten
// times a second): the fraction done, the slice and pass, the channel, the
// wall time elapsed and the estimated time left, the live volume. When stderr
// is a file or a pipe, one labelled line every 10 % and at every pass
// boundary, with the instrument's own clock beside the wall clock (on the
// simulator the two differ).

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

#include "pinhole/acquisition/engine/scan_runner.hpp"

namespace pinhole::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool terminal);
  void update(const acquisition::ScanProgress& p);
  // The first measured channel's final result: the bar's live volume ends as its number.
  void final_volume(double volume_um3);
  // A line of its own (a measurement, a pause): above the bar, which is drawn again below it.
  void note(const std::string& text);
  // Ends the bar's line.
  void done();

 private:
  void draw(const acquisition::ScanProgress& p, double elapsed_s);
  void line(const acquisition::ScanProgress& p, double elapsed_s);

  // The engine's progress and the measurers' results come from different threads.
  std::mutex mutex_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::optional<std::chrono::steady_clock::time_point> last_draw_;
  std::optional<acquisition::ScanProgress> last_;
  std::optional<double> final_volume_um3_;
  int last_decile_ = -1;
  int last_pass_ = -1;
  bool drew_ = false;
};

// "0.8 s", "42 s", "3:07", "1:02:07".
std::string duration_text(double seconds);

}  // namespace pinhole::cli
