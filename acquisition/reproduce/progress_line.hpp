#pragma once
// pinhole reproduce's progress on stderr: one line that each step rewrites
// ("reproduce: step 7 of 31, table 3: measuring threshold 245 ..."), a line
// per step when stderr is not a terminal (a log keeps every step).

#include <chrono>
#include <string>

namespace pinhole::reproduce {

class ProgressLine {
 public:
  explicit ProgressLine(int steps);
  ~ProgressLine();  // ends the line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // The next step begins; `what` says what it does.
  void step(const std::string& what);
  // The same step, a finer part of it (the frame a scan is at).
  void detail(const std::string& what);
  void finish(const std::string& summary);
  double elapsed_s() const;

 private:
  void show(const std::string& text);

  int steps_;
  int done_ = 0;
  bool terminal_;
  bool open_ = false;
  std::string current_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace pinhole::reproduce
