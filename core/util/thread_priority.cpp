#include "core/util/thread_priority.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace pac {

void LowerThisThreadsPriority() {
  // SCHED_IDLE: the scheduler's weight of such a thread is 3 against 1024 for
  // a normal one (nice 10's is 110, which still took a third of the cores
  // from the GUI with a job's six threads; the soak of docs/PERFORMANCE.md).
  // Any thread may lower itself to it. Where it is refused, nice 19.
  sched_param none{};
  none.sched_priority = 0;
  if (::pthread_setschedparam(::pthread_self(), SCHED_IDLE, &none) == 0) return;
  // PRIO_PROCESS with a thread id sets that thread's niceness alone (Linux).
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  (void)::setpriority(PRIO_PROCESS, tid, 19);
}

}  // namespace pac
