#include "core/util/thread_priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace pac {

void LowerThisThreadsPriority() {
  // Nice 19: the scheduler weighs such a thread 15 against 1024 for a normal
  // one. Nice 10 (110) still let a job's several threads take a third of the
  // cores from the GUI, and the soak's frame rate fell under 30. SCHED_IDLE
  // (3) held the frame rate too, but starved the jobs outright on a machine
  // busy with other work (a studio test under the sanitizers never trained
  // its epoch); at nice 19 they still get a share there. docs/PERFORMANCE.md.
  // PRIO_PROCESS with a thread id sets that thread's niceness alone (Linux).
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  (void)::setpriority(PRIO_PROCESS, tid, 19);
}

}  // namespace pac
