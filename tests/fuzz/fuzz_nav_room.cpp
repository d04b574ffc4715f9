// libFuzzer target: a nav room file (`--task-config FILE` of the nav task):
// the room, then the task's first environment with its expert's plan, whose
// search must end (with a plan or an error) for any room.
#include "core/tasks/nav_task.h"
#include "core/tasks/task.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("room.json", data, size);
  pac::fuzz::Try([&] {
    (void)pac::NavRoom::Load(file);
    pac::TaskOptions options;
    options.config_file = file.string();
    const auto task = pac::MakeTask("nav", options);
    auto env = task->Make(task->Sample(0, 0), nullptr);
    (void)task->ExpertAction(*env, 0);
    (void)task->ExpertAction(*env, 1);
  });
  return 0;
}
