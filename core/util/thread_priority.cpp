#include "core/util/thread_priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace pac {

void LowerThisThreadsPriority() {
  // PRIO_PROCESS with a thread id sets that thread's niceness alone (Linux).
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  (void)::setpriority(PRIO_PROCESS, tid, 10);
}

}  // namespace pac
