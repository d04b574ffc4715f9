#pragma once
// The task section (GUI thread, task mode): which task, which environment
// (stream and index: Sample, Next), the expert's demo K run live, the
// episode's reset, nav's view modes and step count, and what the episode is
// doing or how it ended. It owns the task options the command line gave and
// makes a new TaskRunner when another task is picked; the studio swaps it in.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/tasks/task.h"
#include "core/tasks/task_runner.h"
#include "ui/viewport_panel.h"

namespace pac {

class TaskPanel {
 public:
  // first_task: the command line's task, whose options `options` are.
  TaskPanel(std::string first_task, TaskOptions options, std::uint64_t seed, std::int64_t env);

  // The section's widgets. Returns a new runner when the user picked another task.
  std::unique_ptr<TaskRunner> Draw(TaskRunner& runner, const TaskSnapshot& snap, ViewMode& mode);

  // Samples environment (seed, env) of the runner's task, as Sample does.
  void Open(TaskRunner& runner);
  // Opens test environment `index` (the hard-environment finder's row).
  void OpenTest(TaskRunner& runner, std::int64_t index);
  // Runs the expert's demo `demo` live, as Run expert does.
  void RunExpert(TaskRunner& runner, int demo);

  // The command line's task options, for the task they were given with
  // (another task in the selector gets its defaults: --objects holds mugs or furniture, not both).
  TaskOptions OptionsFor(const std::string& name) const { return name == first_task_ ? options_ : TaskOptions{}; }
  std::uint64_t seed() const { return static_cast<std::uint64_t>(seed_); }
  std::int64_t env() const { return env_; }

 private:
  std::vector<std::string> tasks_ = TaskNames();
  std::string first_task_;
  TaskOptions options_;
  int seed_ = 0, env_ = 0, demo_ = 0;
};

}  // namespace pac
