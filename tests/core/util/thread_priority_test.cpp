// The studio's background jobs lower their own threads, and only theirs:
// the GUI thread keeps its priority, and threads a job starts (torch's, the
// worker pool's) inherit the job's.
#include "core/util/thread_priority.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <thread>

namespace pac {
namespace {

struct Priority {
  int policy = -1;
  int nice = 0;
};

Priority Mine() {
  Priority p;
  sched_param param{};
  (void)::pthread_getschedparam(::pthread_self(), &p.policy, &param);
  p.nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
  return p;
}

bool Lowered(const Priority& p) { return p.nice == 19; }

TEST(ThreadPriorityTest, AJobsThreadAndTheThreadsItStartsYieldAndTheCallerDoesNot) {
  const Priority before = Mine();
  ASSERT_FALSE(Lowered(before)) << "the test runs at a lowered priority already";
  Priority job, child;
  std::thread([&] {
    LowerThisThreadsPriority();
    job = Mine();
    std::thread([&] { child = Mine(); }).join();
  }).join();
  EXPECT_TRUE(Lowered(job)) << "policy " << job.policy << ", nice " << job.nice;
  EXPECT_TRUE(Lowered(child)) << "policy " << child.policy << ", nice " << child.nice;
  const Priority after = Mine();
  EXPECT_EQ(after.policy, before.policy);
  EXPECT_EQ(after.nice, before.nice);
}

}  // namespace
}  // namespace pac
