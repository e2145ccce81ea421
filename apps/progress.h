#pragma once
// A progress line on stderr: redrawn in place (carriage return) on a terminal; on a file or
// pipe (a cluster job's log, `2> log`), one full line at most every `interval` seconds and at the
// end, so logs stay readable instead of holding thousands of overwritten updates.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

namespace habanero::app {

class ProgressLine {
 public:
  explicit ProgressLine(double interval_seconds = 10.0)
      : terminal_(isatty(STDERR_FILENO) == 1), interval_(interval_seconds) {}

  /// Shows `text`; `last` marks the final update (always shown, then a newline).
  void show(const std::string& text, bool last = false) {
    const auto now = std::chrono::steady_clock::now();
    if (terminal_) {
      std::fprintf(stderr, "\r%s   %s", text.c_str(), last ? "\n" : "");
      std::fflush(stderr);
      return;
    }
    if (!last && shown_ && std::chrono::duration<double>(now - last_).count() < interval_) {
      pending_ = text;
      return;
    }
    std::fprintf(stderr, "%s\n", text.c_str());
    std::fflush(stderr);
    pending_.clear();
    shown_ = true;
    last_ = now;
  }
  /// "WHAT, step DONE/TOTAL, E s elapsed, ETA R s" since `started` (the last when done ==
  /// total).
  void show_steps(const char* what, long done, long total,
                  std::chrono::steady_clock::time_point started) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta = done > 0 ? elapsed / static_cast<double>(done) *
                                      static_cast<double>(std::max(0L, total - done))
                                : 0.0;
    char text[200];
    std::snprintf(text, sizeof text, "%s, step %ld/%ld, %.0f s elapsed, ETA %.0f s", what, done,
                  total, elapsed, eta);
    show(text, done == total);
  }
  /// Ends the line: a newline on a terminal, the last update if it was held back otherwise.
  void finish() {
    if (terminal_) {
      std::fprintf(stderr, "\n");
    } else if (!pending_.empty()) {
      std::fprintf(stderr, "%s\n", pending_.c_str());
      pending_.clear();
    }
    std::fflush(stderr);
  }

 private:
  bool terminal_;
  double interval_;
  bool shown_ = false;
  std::string pending_;  // an update held back by the interval
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace habanero::app
