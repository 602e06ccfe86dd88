#include "progress_line.hpp"

#include <unistd.h>

#include <cstdio>

namespace pinhole::reproduce {

ProgressLine::ProgressLine(int steps)
    : steps_(steps),
      terminal_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() {
  if (open_) std::fputc('\n', stderr);
}

double ProgressLine::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressLine::step(const std::string& what) {
  ++done_;
  current_ =
      "reproduce: step " + std::to_string(done_) + " of " + std::to_string(steps_) + ", " + what;
  show(current_ + " ...");
}

void ProgressLine::detail(const std::string& what) {
  // A log would fill with every frame: only a terminal shows the details.
  if (terminal_) show(current_ + " ... " + what);
}

void ProgressLine::finish(const std::string& summary) {
  show("reproduce: " + summary);
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

void ProgressLine::show(const std::string& text) {
  if (terminal_) {
    // Back to the line's start, the text, the rest of the old line cleared.
    std::fprintf(stderr, "\r%s\033[K", text.c_str());
    open_ = true;
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
}

}  // namespace pinhole::reproduce
