#include "core/util/log.h"

#include <atomic>
#include <chrono>
#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "core/util/error.h"

namespace pac {
namespace {
constexpr std::size_t kRingSize = 2000;
std::atomic<bool> g_quiet{false};
const auto kStart = std::chrono::steady_clock::now();
}  // namespace

Log& Log::Get() {
  static Log log;
  return log;
}

void Log::Write(LogLevel level, std::string_view message) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - kStart).count();
  std::lock_guard lock(mu_);
  LogEntry entry{next_seq_++, t, level, std::string(message)};
  if (level >= echo_level_) {
    std::fprintf(stderr, "[%8.3f] %-7s %s\n", t, LogLevelName(level), entry.message.c_str());
  }
  if (ring_.size() < kRingSize) {
    ring_.push_back(std::move(entry));
  } else {
    ring_[(entry.seq - 1) % kRingSize] = std::move(entry);
  }
}

std::vector<LogEntry> Log::Since(std::uint64_t after_seq) const {
  std::lock_guard lock(mu_);
  std::vector<LogEntry> out;
  for (const auto& e : ring_) {
    if (e.seq > after_seq) out.push_back(e);
  }
  std::sort(out.begin(), out.end(), [](const LogEntry& a, const LogEntry& b) { return a.seq < b.seq; });
  return out;
}

void Log::SetEchoLevel(LogLevel level) {
  std::lock_guard lock(mu_);
  echo_level_ = level;
}

void SetTerminalLevel(const std::string& level) {
  if (level == "quiet") {
    Log::Get().SetEchoLevel(LogLevel::kWarning);
  } else if (level == "info") {
    Log::Get().SetEchoLevel(LogLevel::kInfo);
  } else if (level == "debug") {
    Log::Get().SetEchoLevel(LogLevel::kDebug);
  } else {
    throw UsageError("--log-level must be quiet, info or debug (not '" + level + "')");
  }
  g_quiet = level == "quiet";
}

bool TerminalQuiet() { return g_quiet; }

void Say(const char* format, ...) {
  if (g_quiet) return;
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
}

void LogDebug(std::string_view m) { Log::Get().Write(LogLevel::kDebug, m); }
void LogInfo(std::string_view m) { Log::Get().Write(LogLevel::kInfo, m); }
void LogWarning(std::string_view m) { Log::Get().Write(LogLevel::kWarning, m); }
void LogError(std::string_view m) { Log::Get().Write(LogLevel::kError, m); }

const char* LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kError: return "error";
  }
  return "?";
}

}  // namespace pac
