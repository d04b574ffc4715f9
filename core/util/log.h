#pragma once
// Process-wide log: every layer writes here; the terminal and the studio's Log
// panel read from it. Thread-safe.
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace pac {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

struct LogEntry {
  std::uint64_t seq = 0;   // Increasing sequence number, for incremental readers.
  double time_s = 0.0;     // Wall-clock seconds since the process started.
  LogLevel level = LogLevel::kInfo;
  std::string message;
};

// A bounded ring of recent log entries plus an optional echo to stderr.
class Log {
 public:
  static Log& Get();

  void Write(LogLevel level, std::string_view message);
  // Entries with seq > after_seq, oldest first (at most the ring's size).
  std::vector<LogEntry> Since(std::uint64_t after_seq) const;
  void SetEchoLevel(LogLevel level);  // Entries at or above it go to stderr.

 private:
  Log() = default;
  mutable std::mutex mu_;
  std::vector<LogEntry> ring_;  // guarded by mu_
  std::uint64_t next_seq_ = 1;  // guarded by mu_
  LogLevel echo_level_ = LogLevel::kInfo;  // guarded by mu_
};

// How much goes to the terminal (--log-level): quiet, warnings and errors
// only (no log lines below them, no progress lines, no per-epoch or stage
// summaries: Say and ProgressLine write nothing); info, the default; debug,
// the debug lines too (where the assets come from, ...). A verb's result on
// stdout and its error messages come whatever the level. Parses "quiet",
// "info", "debug"; anything else throws UsageError.
void SetTerminalLevel(const std::string& level);
// Whether the terminal is quiet (SetTerminalLevel("quiet")).
bool TerminalQuiet();
// A verb's line for the person at the terminal (a stage begun, an epoch's
// summary), printf-style, to stderr unless quiet.
void Say(const char* format, ...) __attribute__((format(printf, 1, 2)));

void LogDebug(std::string_view message);
void LogInfo(std::string_view message);
void LogWarning(std::string_view message);
void LogError(std::string_view message);
const char* LogLevelName(LogLevel level);

}  // namespace pac
