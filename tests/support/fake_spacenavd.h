#pragma once
// A stand-in for spacenavd in the tests: a UNIX socket speaking libspnav's
// wire protocol as spacenavd's protocol 0 does (it ignores the client's
// protocol request, so libspnav falls back to 0 and sends its sensitivity),
// then events of 8 int32: motion (0, tx ty tz rx ry rz, period ms), button
// press (1, n) and release (2, n), on a schedule relative to the handshake.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace pac::test {

class FakeSpacenavd {
 public:
  using Axes = std::array<int, 6>;

  // A short socket path (UNIX socket paths are limited to 107 bytes, a build folder may be deep).
  static std::filesystem::path SocketPath(const std::string& name) {
    return std::filesystem::temp_directory_path() / ("pacstudio-" + std::to_string(::getpid()) + "-" + name + ".sock");
  }

  explicit FakeSpacenavd(std::filesystem::path socket) : path_(std::move(socket)) {
    std::filesystem::remove(path_);
    listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, 1) != 0) {
      throw std::runtime_error("fake spacenavd: cannot listen on " + path_.string());
    }
  }
  ~FakeSpacenavd() { Stop(); }

  // Motion `axes` every 1/rate_hz seconds for start <= t < end, then a zero
  // motion at end, as spacenavd sends when the puck is let go.
  void AddMotion(double start, double end, Axes axes, double rate_hz = 60.0) {
    const int period_ms = static_cast<int>(1000.0 / rate_hz);
    for (double t = start; t < end; t += 1.0 / rate_hz) Add(t, {0, axes[0], axes[1], axes[2], axes[3], axes[4], axes[5], period_ms});
    Add(end, {0, 0, 0, 0, 0, 0, 0, period_ms});
  }
  // `count` motion events written in one go at t (a backlog).
  void AddBurst(double t, int count, Axes axes) {
    for (int i = 0; i < count; ++i) Add(t, {0, axes[0], axes[1], axes[2], axes[3], axes[4], axes[5], 8});
  }
  void AddButton(double t, int button) {
    Add(t, {1, button, 0, 0, 0, 0, 0, 0});
    Add(t + 0.1, {2, button, 0, 0, 0, 0, 0, 0});
  }
  // Accepts one client and plays the schedule to it, in a thread.
  void Start() {
    std::stable_sort(schedule_.begin(), schedule_.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
    thread_ = std::thread([this] { Serve(); });
  }
  // Closes the connection and the socket (the daemon goes away).
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    listen_fd_ = -1;
    std::filesystem::remove(path_);
  }
  bool handshake_done() const { return handshake_; }
  int events_sent() const { return sent_; }

 private:
  struct Event {
    double t;
    std::array<std::int32_t, 8> words;
  };
  void Add(double t, std::array<std::int32_t, 8> words) { schedule_.push_back({t, words}); }

  bool WaitReadable(int fd, int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) > 0;
  }

  void Serve() {
    int client = -1;
    while (!stop_ && client < 0) {
      if (WaitReadable(listen_fd_, 50)) client = ::accept(listen_fd_, nullptr, nullptr);
    }
    if (client < 0) return;
    // The protocol request (4 bytes), left unanswered; then libspnav's sensitivity (4 bytes) after its 300 ms wait.
    char buf[8];
    std::size_t got = 0;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (got < 8 && !stop_ && std::chrono::steady_clock::now() < give_up) {
      if (!WaitReadable(client, 50)) continue;
      const ssize_t n = ::read(client, buf + got, 8 - got);
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    handshake_ = got == 8;
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t i = 0;
    while (!stop_ && i < schedule_.size()) {
      const auto due = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(schedule_[i].t));
      if (std::chrono::steady_clock::now() < due) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      // Everything due now goes out in one write (a burst is one write).
      std::vector<std::int32_t> out;
      while (i < schedule_.size() && t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(schedule_[i].t)) <= std::chrono::steady_clock::now()) {
        out.insert(out.end(), schedule_[i].words.begin(), schedule_[i].words.end());
        ++i;
      }
      const char* p = reinterpret_cast<const char*>(out.data());
      std::size_t left = out.size() * sizeof(std::int32_t);
      while (left > 0) {
        const ssize_t n = ::send(client, p, left, MSG_NOSIGNAL);
        if (n <= 0) break;
        p += n;
        left -= static_cast<std::size_t>(n);
      }
      sent_ += static_cast<int>(out.size() / 8);
    }
    while (!stop_) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::close(client);
  }

  std::filesystem::path path_;
  int listen_fd_ = -1;
  std::vector<Event> schedule_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, handshake_{false};
  std::atomic<int> sent_{0};
};

}  // namespace pac::test
