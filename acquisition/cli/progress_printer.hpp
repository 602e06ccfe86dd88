#pragma once
// Scan progress on stderr: a redrawn bar with ETA and live volume on a terminal,
// plain lines (every 10 % and at pass boundaries) when stderr is a file or pipe.

#include "pinhole/acquisition/engine/scan_runner.hpp"

namespace pinhole::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool terminal) : terminal_(terminal) {}
  void update(const acquisition::ScanProgress& p);
  void done();

 private:
  bool terminal_;
  int last_decile_ = -1;
  int last_pass_ = -1;
  bool drew_ = false;
};

}  // namespace pinhole::cli
