#include "core/util/progress_line.h"

#include "core/util/log.h"

#include <unistd.h>

#include <cstdarg>
#include <vector>

namespace pac {
namespace {
bool IsTerminal(std::FILE* out) { return isatty(fileno(out)) == 1; }
}  // namespace

ProgressLine::ProgressLine(std::FILE* out)
    : ProgressLine(out, IsTerminal(out), IsTerminal(out) ? kTerminalIntervalS : kLogIntervalS) {}

ProgressLine::ProgressLine(std::FILE* out, bool terminal, double interval_s)
    : out_(out), terminal_(terminal), interval_s_(interval_s) {}

void ProgressLine::Update(const std::string& text, bool last) {
  if (TerminalQuiet()) return;  // --log-level quiet
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_write_).count();
  if (wrote_ && (text == text_ || (!last && since < interval_s_))) return;
  if (terminal_) {
    // Pad with blanks over the end of a longer previous line.
    std::fprintf(out_, "\r%s%*s", text.c_str(), static_cast<int>(width_ > text.size() ? width_ - text.size() : 0), "");
    width_ = text.size();
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
  wrote_ = true;
  text_ = text;
  last_write_ = now;
}

void ProgressLine::Finish() {
  wrote_ = false;  // the next update starts a new line at once
  if (!terminal_ || width_ == 0) return;
  std::fprintf(out_, "\n");
  std::fflush(out_);
  width_ = 0;
}

void ProgressLine::Clear() {
  wrote_ = false;
  if (!terminal_ || width_ == 0) return;
  std::fprintf(out_, "\r%*s\r", static_cast<int>(width_), "");
  std::fflush(out_);
  width_ = 0;
}

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0.0)) return "unknown";
  if (seconds < 90.0) return Sprintf("%.0f s", seconds);
  if (seconds < 90.0 * 60.0) return Sprintf("%.0f min", seconds / 60.0);
  return Sprintf("%.1f h", seconds / 3600.0);
}

std::string Sprintf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::vector<char> b(static_cast<std::size_t>(n > 0 ? n : 0) + 1);
  std::vsnprintf(b.data(), b.size(), format, again);
  va_end(again);
  return std::string(b.data(), b.size() - 1);
}

}  // namespace pac
