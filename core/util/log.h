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

void LogDebug(std::string_view message);
void LogInfo(std::string_view message);
void LogWarning(std::string_view message);
void LogError(std::string_view message);
const char* LogLevelName(LogLevel level);

}  // namespace pac
