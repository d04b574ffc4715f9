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
  // kExecute: the jogged decision (grasp: the grasp at the setpoint, from a fresh episode).
  // kRecord: a fresh episode whose decisions are recorded; kStopRecording: drop it.
  // kReplay: builds `spec`'s environment and does `actions` live (a dataset's demo).
  // kRunPolicy: builds `spec`'s environment and does a policy's `decisions`
  // live (core/learn/takeover.h), in double precision as rollouts do them,
  // until a person takes over: a kTakeOver intent, a twist that moves, or the
  // decisions running out (`takeover_after` of them, when not negative)
  // before the episode ends. At the takeover the environment is set to where
  // the decisions done so far lead when rounded to float32, as the dataset
  // stores them (so that the correction replays exactly), and from there the
  // episode is recorded, its first actions the policy's, as a correction of
  // `policy` (docs/TELEOP.md, "Taking over").
  // kTakeOver is taken at once (not queued): it ends the policy's part after
  // the decision in progress.
  enum class Type { kSample, kRunExpert, kPlay, kPause, kSetRealTimeFactor, kAct, kResetEpisode, kExecute,
                    kRecord, kStopRecording, kReplay, kRunPolicy, kTakeOver };
  Type type = Type::kSample;
  std::uint64_t seed = 0;   // kSample
  std::int64_t index = 0;   // kSample
  int demo = 0;             // kRunExpert
  double value = 1.0;       // kSetRealTimeFactor
  Eigen::VectorXd action{};  // kAct: one action by hand (keyboard, later teleoperation)
  EnvSpec spec{};                        // kReplay
  std::vector<Eigen::VectorXf> actions{};  // kReplay
  std::vector<Eigen::VectorXd> decisions{};  // kRunPolicy
  int takeover_after = -1;                 // kRunPolicy
  nlohmann::json policy = nullptr;         // kRunPolicy: what a correction records of the policy
};

// A finished episode driven by hand: the environment and the actions done
// (float32, as a dataset stores them), enough to re-simulate it exactly.
struct HandEpisode {
  EnvSpec spec;
  std::vector<Eigen::VectorXf> actions;
  bool success = false;
  double cost = 1.0;
  // Merged into the demo's info when it is recorded (a simulated operator's
  // source and attempts); empty for a person's.
  nlohmann::json info = nlohmann::json::object();
  int demo = -1;  // a person's: -1; the simulated operator's: its demo number in the environment
  // A correction: the decision at which the person took over from `policy`
  // (DemoRecord's fields of the same names); -1 otherwise.
  int takeover_step = -1;
  nlohmann::json policy = nullptr;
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
  bool busy = false;                          // an episode or a decision is running
  std::size_t pending_intents = 0;            // posted, not yet taken (busy or not: idle when both are 0)
  bool done = false, success = false;
  double cost = 1.0;
  std::string ended_by;                       // who drove the last episode that ended ("by hand", "policy, not taken over", ...)
  int demo = 0;                               // -1: the last episode was driven by hand
  int demos_per_env = 1;
  Eigen::Isometry3d end_effector = Eigen::Isometry3d::Identity();  // nav: the base
  Eigen::VectorXd jog_action;                 // grasp: the action at the jogged setpoint
  bool jog = false;                           // the task has free motion (grasp)
  bool recording = false;                     // this episode's decisions are being recorded
  int recorded_actions = 0;
  std::uint64_t episodes_finished = 0;        // hand episodes handed out by TakeEpisodes
  int replay_step = -1;                       // replaying: actions done so far; -1 otherwise
  bool policy_running = false;                // kRunPolicy: the policy drives (replay_step: its decisions so far)
  std::string policy_kind;                    // kRunPolicy: which (its record's kind: "prior", "posterior")
  int takeover_step = -1;                     // recording a correction: the decision the person took over at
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
  // Teleoperation: the latest twist (world frame) replaces the previous one;
  // one older than 0.3 s counts as zero (a stalled sender stops the robot).
  void SetTwist(const Twist& twist);
  // Recorded episodes that ended since the last call, oldest first: all, or
  // only the corrections (the Prior section saves them), or only the others
  // (the Recording section's).
  enum class Which { kAll, kCorrections, kOthers };
  std::vector<HandEpisode> TakeEpisodes(Which which = Which::kAll);
  const Task& task() const { return *task_; }

 private:
  struct Stopped {};  // thrown from the step observer to abandon an episode at shutdown
  void Run(std::stop_token stop);
  void BuildLocked(const EnvSpec& spec);
  void PublishLocked();
  void OnStep(std::stop_token& stop);
  void FinishEpisodeLocked(const std::string& who);
  // One decision by hand, recorded when recording; runs unlocked, paced by OnStep.
  void ActByHand(const Eigen::VectorXd& action, std::stop_token& stop);
  void Anchor();

  std::unique_ptr<Task> task_;
  std::unique_ptr<Environment> env_;       // runner thread only (built under mu_ before it starts)
  mutable std::mutex mu_;
  std::condition_variable_any cv_;
  std::deque<TaskIntent> intents_;          // guarded by mu_
  TaskSnapshot snapshot_;                   // guarded by mu_
  bool playing_ = true;                     // guarded by mu_
  double rtf_ = 1.0;                        // guarded by mu_
  Twist twist_;                                            // guarded by mu_
  std::chrono::steady_clock::time_point twist_time_{}, moving_time_{};  // guarded by mu_
  bool recording_ = false;                                 // guarded by mu_
  bool takeover_requested_ = false;                        // guarded by mu_: while the policy drives
  HandEpisode episode_;                                    // guarded by mu_: the one being recorded
  std::vector<HandEpisode> finished_;                      // guarded by mu_
  std::chrono::steady_clock::time_point last_jog_{};       // runner thread only
  bool twist_decided_ = false;                             // runner thread only: the last tick made a decision
  std::chrono::steady_clock::time_point anchor_wall_;  // runner thread only: real-time pacing
  double anchor_sim_ = 0.0;                            // runner thread only
  std::chrono::steady_clock::time_point window_start_;  // runner thread only: rate measurement
  int window_steps_ = 0;                                // runner thread only
  std::jthread thread_;
};

}  // namespace pac
