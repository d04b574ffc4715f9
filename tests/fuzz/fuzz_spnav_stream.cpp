// libFuzzer target: the byte stream a spacenavd sends, from its first byte
// (during libspnav's handshake, as an old daemon does) to its close, read by
// the studio's SpaceMouse as it polls once a frame. Whatever the bytes, Poll
// must return, and a closed daemon must read as gone.
#include <sys/socket.h>
#include <sys/un.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "devices/spacemouse.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::filesystem::path SocketPath() { return pac::fuzz::ScratchDir() / "spnav.sock"; }

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("SPNAV_SOCKET", SocketPath().c_str(), 1);
  // As pacstudio's main() does: libspnav writes its handshake with write(),
  // and a daemon that has hung up would end the process with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = SocketPath();
  std::filesystem::remove(path);
  const int listener = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  if (listener < 0 || ::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listener, 1) != 0) std::abort();
  // The daemon: accept, send every byte at once, hold the connection a moment, close.
  std::thread daemon([&] {
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return;
    const int client = ::accept(listener, nullptr, nullptr);
    if (client < 0) return;
    std::size_t sent = 0;
    while (sent < size) {
      const ssize_t n = ::send(client, data + sent, size - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<std::size_t>(n);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ::close(client);
  });
  pac::fuzz::Try([&] {
    pac::SpaceMouse mouse;
    for (int frame = 0; frame < 100 && mouse.connected(); ++frame) {
      (void)mouse.Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  daemon.join();
  ::close(listener);
  return 0;
}
