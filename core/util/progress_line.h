#pragma once
// The one progress line of a long command-line job (collect, rollout,
// train-posterior, bound, eval, hard-envs, and the pipeline that runs them).
//
// On a terminal it redraws itself in place ("\r"), at most ten times a second.
// Into a file or a pipe (a headless server's nohup log, CI) it writes whole
// lines instead: the first update, then at most one every 30 s, then the last; so a day-long pipeline leaves a log that `tail` can read,
// where redraws would have left megabytes of one line.
//
// Single-threaded: call it from the thread that waits on the work (the rollout
// pool calls its progress callback there).
#include <chrono>
#include <cstdio>
#include <string>

namespace pac {

class ProgressLine {
 public:
  static constexpr double kTerminalIntervalS = 0.1;
  static constexpr double kLogIntervalS = 30.0;

  // Writes to `out`: a terminal when `out` is a tty, with that form's interval.
  explicit ProgressLine(std::FILE* out = stderr);
  // At most one write every `interval_s` seconds, besides the first and last.
  ProgressLine(std::FILE* out, bool terminal, double interval_s);

  // The current state of the job, without a newline. `last` marks the final
  // update (all done), which a log always gets.
  void Update(const std::string& text, bool last = false);
  // Keeps the last state: a terminal's line is ended with a newline; a log's
  // lines are already whole. The next update (a new phase) is written at once.
  void Finish();
  // Ends the line for a message that replaces it (an epoch's summary, an
  // error): a terminal's line is blanked so the message starts in column 0.
  void Clear();

  bool terminal() const { return terminal_; }

 private:
  std::FILE* out_;
  bool terminal_;
  double interval_s_;
  bool wrote_ = false;
  std::string text_;       // the last written, not written twice
  std::size_t width_ = 0;  // of the line now on the terminal
  std::chrono::steady_clock::time_point last_write_{};
};

// A time left for a person: "40 s", "12 min", "3.4 h".
std::string FormatDuration(double seconds);

// printf into a std::string, for the progress text.
std::string Sprintf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace pac
