#include "core/util/allocator.h"

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace pac {
namespace {
std::atomic<bool> keeping{false};
}  // namespace

bool KeepingLargeBlocks() { return keeping; }

void KeepLargeBlocksForReuse() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* choice = std::getenv("PACSTUDIO_MALLOC");
    if (choice != nullptr && std::strcmp(choice, "system") == 0) return;  // glibc's defaults (bench train-prior's comparison)
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.") != nullptr) return;
    ::mallopt(M_MMAP_MAX, 0);                // no block gets a mapping of its own
    ::mallopt(M_TRIM_THRESHOLD, 1 << 30);    // a heap's top is returned only past 1 GiB free
    keeping = true;
  });
}

void ReturnFreeMemory() { ::malloc_trim(0); }

}  // namespace pac
