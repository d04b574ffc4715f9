#pragma once
// A task's environment run by its own thread, for the studio: sample an
// environment, run the scripted expert live in (a factor of) real time,
// pause it. Like SimRunner, the GUI sends intents and copies snapshots; only
// the runner's thread touches the environment.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <stop_token>
#include <thread>

#include "core/sim/sim_runner.h"
#include "core/tasks/task.h"

namespace pac {

struct TaskIntent {
  enum class Type { kSample, kRunExpert, kPlay, kPause, kSetRealTimeFactor, kAct, kResetEpisode };
  Type type = Type::kSample;
  std::uint64_t seed = 0;   // kSample
  std::int64_t index = 0;   // kSample
  int demo = 0;             // kRunExpert
  double value = 1.0;       // kSetRealTimeFactor
  Eigen::VectorXd action{};  // kAct: one action by hand (keyboard, later teleoperation)
};

struct TaskSnapshot {
  SimSnapshot sim;                            // poses, time, rates of the current environment
  std::uint64_t scene_version = 0;            // changes when a new environment is built
  std::shared_ptr<const SceneDesc> scene;     // the environment's scene (what to draw)
  RenderOptions observation_options;          // how its task camera is drawn
  Camera task_camera;                         // where the task camera is now
  bool has_map = false;                       // the task draws a top-down map (nav)
  RgbImage map;                               // with the episode's trajectory
  std::int64_t episode_steps = 0;             // decisions (nav: primitives) or physics steps
  EnvSpec spec;
  bool busy = false;                          // the expert is running
  bool done = false, success = false;
  double cost = 1.0;
  int demo = 0;                               // -1: the last episode was driven by hand
  int demos_per_env = 1;
};

class TaskRunner {
 public:
  // Samples environment (seed, index) of `task` and starts the thread.
  TaskRunner(std::unique_ptr<Task> task, std::uint64_t seed, std::int64_t index);
  ~TaskRunner();
  TaskRunner(const TaskRunner&) = delete;
  TaskRunner& operator=(const TaskRunner&) = delete;

  void Post(const TaskIntent& intent);
  void Sync(TaskSnapshot& out) const;
  const Task& task() const { return *task_; }

 private:
  struct Stopped {};  // thrown from the step observer to abandon an episode at shutdown
  void Run(std::stop_token stop);
  void BuildLocked(std::uint64_t seed, std::int64_t index);
  void PublishLocked();
  void OnStep(std::stop_token& stop);
  void FinishEpisodeLocked(const std::string& who);

  std::unique_ptr<Task> task_;
  std::unique_ptr<Environment> env_;       // runner thread only (built under mu_ before it starts)
  mutable std::mutex mu_;
  std::condition_variable_any cv_;
  std::deque<TaskIntent> intents_;          // guarded by mu_
  TaskSnapshot snapshot_;                   // guarded by mu_
  bool playing_ = true;                     // guarded by mu_
  double rtf_ = 1.0;                        // guarded by mu_
  std::chrono::steady_clock::time_point anchor_wall_;  // runner thread only: real-time pacing
  double anchor_sim_ = 0.0;                            // runner thread only
  std::chrono::steady_clock::time_point window_start_;  // runner thread only: rate measurement
  int window_steps_ = 0;                                // runner thread only
  std::jthread thread_;
};

}  // namespace pac
