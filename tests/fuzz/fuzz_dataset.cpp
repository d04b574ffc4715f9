// libFuzzer target: an HDF5 demonstration dataset as `dataset validate` and
// `train-prior` read it: opened, its summary listed, every demo read.
//
// Debian's HDF5 1.10.8 itself crashes (H5HG_read, from H5Aread) and loops
// forever on some damaged files. The product reads a dataset in a child
// process first (ValidateDataset), so such a file is refused naming itself;
// here, too, each input is read first in a child. A child whose fault happens
// inside libhdf5 (a frame of libhdf5 on the stack when the signal came), or
// that hangs past the limit, is HDF5's, not ours: the input is set aside and
// counted. Every other input (one that reads, one that is refused, one whose
// child crashed in pacstudio's code) is then read in this process, under the
// sanitizers and with libFuzzer's coverage, so a fault of ours is a finding.
// HDF5 also asks for gigabytes it never touches on some files (4 GB for an
// object header whose size is garbage: regression_hdf5_asks_for_4gb), so
// scripts/fuzz lets this target's single allocations reach 8 GB; memory in
// use is still held to 2 GB (-rss_limit_mb), which a claimed size that is
// filled in would pass.
#include <dlfcn.h>
#include <execinfo.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/util/isolated.h"
#include "datasets/hdf5_dataset.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

// The file a child makes when HDF5 faulted in it (made with open(2), which a
// signal handler may call).
std::string marker;

// Whether a frame of the current stack lies in libhdf5.
bool Hdf5OnStack() {
  void* frames[128];
  const int n = ::backtrace(frames, 128);
  for (int i = 0; i < n; ++i) {
    Dl_info info{};
    if (::dladdr(frames[i], &info) != 0 && info.dli_fname != nullptr && std::strstr(info.dli_fname, "libhdf5") != nullptr) return true;
  }
  return false;
}

// In the child: a fault inside libhdf5 leaves the marker and ends it; any
// other fault ends it by its signal, as without this handler.
void OnFault(int sig) {
  if (Hdf5OnStack()) {
    const int fd = ::open(marker.c_str(), O_CREAT | O_WRONLY, 0600);
    if (fd >= 0) ::close(fd);
    ::_exit(1);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::atomic<long> set_aside{0};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("demos.hdf5", data, size);
  if (marker.empty()) marker = (pac::fuzz::ScratchDir() / "hdf5-faulted").string();
  std::filesystem::remove(marker);
  const pac::IsolatedResult r = pac::RunIsolated(
      [&] {
        for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, OnFault);
        void* frame[1];
        (void)::backtrace(frame, 1);  // loads libgcc's unwinder now, not in the handler
        try {
          (void)pac::ValidateDatasetInProcess(file, true);
        } catch (const pac::Error&) {
        }
        return std::string();
      },
      3.0);  // well within -timeout=10, which an input spends twice when libFuzzer checks it for leaks
  if (std::filesystem::exists(marker) || r.status == pac::IsolatedResult::Status::kTimedOut) {
    if (set_aside.fetch_add(1) % 100 == 0) {
      std::fprintf(stderr, "fuzz_dataset: %ld input(s) set aside: HDF5 itself crashed or hung on them\n", set_aside.load());
    }
    return 0;
  }
  pac::fuzz::Try([&] { (void)pac::ValidateDatasetInProcess(file, true); });
  return 0;
}
