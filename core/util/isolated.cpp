#include "core/util/isolated.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <exception>

#include "core/util/error.h"

namespace pac {
namespace {

bool WriteAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

IsolatedResult RunIsolated(const std::function<std::string()>& work, double limit_s) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw ResourceError("cannot make a pipe for a reading process");
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw ResourceError("cannot start a reading process (fork failed)");
  }
  if (child == 0) {
    ::close(fds[0]);
    // A crash here is the library's on a damaged file: the child dies of its
    // signal and the parent says so. Handlers inherited from the parent (a
    // sanitizer's, libFuzzer's) would instead report it as the parent's crash.
    for (const int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS}) std::signal(sig, SIG_DFL);
    char status = 1;
    std::string bytes;
    try {
      bytes = work();
    } catch (const std::exception& e) {
      status = 0;
      bytes = e.what();
    } catch (...) {
      status = 0;
      bytes = "an exception of unknown type";
    }
    const std::uint64_t n = bytes.size();
    const bool ok = WriteAll(fds[1], &status, 1) && WriteAll(fds[1], reinterpret_cast<const char*>(&n), sizeof n) &&
                    WriteAll(fds[1], bytes.data(), bytes.size());
    ::_exit(ok ? 0 : 1);  // no destructors, no atexit handlers of the parent's state
  }
  ::close(fds[1]);
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  bool timed_out = false;
  char buffer[1 << 16];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r <= 0) continue;  // EINTR or nothing yet
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  IsolatedResult r;
  if (timed_out) {
    r.status = IsolatedResult::Status::kTimedOut;
  } else if (WIFSIGNALED(status)) {
    r.status = IsolatedResult::Status::kCrashed;
    r.signal = WTERMSIG(status);
  } else {
    std::uint64_t n = 0;
    if (answer.size() >= 1 + sizeof n) std::copy_n(answer.data() + 1, sizeof n, reinterpret_cast<char*>(&n));
    if (answer.size() < 1 + sizeof n || answer.size() - 1 - sizeof n != n) {
      r.status = IsolatedResult::Status::kNoAnswer;
    } else {
      r.status = answer[0] == 1 ? IsolatedResult::Status::kOk : IsolatedResult::Status::kError;
      r.bytes = answer.substr(1 + sizeof n);
    }
  }
  return r;
}

double ReadTimeLimitSeconds() {
  if (const char* e = std::getenv("PACSTUDIO_READ_TIMEOUT_S"); e != nullptr && *e != '\0') {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && *end == '\0' && v > 0.0 && std::isfinite(v)) return v;
    throw UsageError(std::string("PACSTUDIO_READ_TIMEOUT_S must be a positive number of seconds, not '") + e + "'");
  }
  return 300.0;
}

std::string DescribeFailure(const IsolatedResult& r, double limit_s) {
  switch (r.status) {
    case IsolatedResult::Status::kTimedOut:
      return "did not finish within " + std::to_string(static_cast<long long>(std::ceil(limit_s))) +
             " s (PACSTUDIO_READ_TIMEOUT_S sets the limit)";
    case IsolatedResult::Status::kCrashed:
      return "crashed (signal " + std::to_string(r.signal) + ")";
    case IsolatedResult::Status::kNoAnswer:
      return "ended without an answer";
    case IsolatedResult::Status::kOk:
    case IsolatedResult::Status::kError:
      break;
  }
  return r.bytes;
}

}  // namespace pac
