#pragma once
// Episodes as plain data: what one demonstration holds in memory, the loop
// that records one from an environment, and a set of them as the prior's
// training takes it. datasets/ writes and reads them
// as HDF5 files (hdf5_dataset.h: ReadDemoSet); core/learn trains on them and
// knows nothing of files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <functional>

#include "core/render/image.h"
#include "core/tasks/task.h"
#include "core/tasks/task_runner.h"

namespace pac {

struct DemoRecord {
  EnvSpec env;
  int demo = -1;      // the expert's demo mode; the simulated operator's demo number in the environment; -1 by a person
  bool success = false;
  nlohmann::json info = nlohmann::json::object();
  std::vector<Eigen::VectorXf> actions;  // one per step
  std::vector<float> rewards;
  std::vector<Eigen::VectorXf> states;
  std::vector<DepthImage> depth;         // empty where the task has none
  std::vector<RgbImage> rgb;
  std::vector<Eigen::VectorXf> obs_state;
  // A correction (docs/TELEOP.md, "Taking over"): a policy's episode a person
  // took over at decision `takeover_step` (its first takeover_step actions are
  // the policy's, the rest the person's), and the policy (`policy`: its kind,
  // checkpoint folder, weights hash and latent). -1: not a correction.
  int takeover_step = -1;
  nlohmann::json policy = nullptr;
  bool correction() const { return takeover_step >= 0; }
  int num_samples() const { return static_cast<int>(actions.size()); }
};

// Demonstrations split into training and validation, with what a checkpoint
// records of where they came from.
struct DemoSet {
  std::string name;  // how messages name the set: its file as the user gave it
  nlohmann::json env_args = nlohmann::json::object();  // the recording's (task, task_config, observation_camera, ...)
  std::vector<DemoRecord> train, valid;
  // Identity, written into the checkpoint and compared on resume: path,
  // hash (of the file's bytes), demos, env_seeds, train_demos, valid_demos.
  nlohmann::json source = nlohmann::json::object();
  std::string task() const { return env_args.value("task", std::string()); }
};

// What restores the simulation's moving parts at a step: each moving or
// kinematic body's position and quaternion (w, x, y, z), then every robot's
// joint positions and velocities.
Eigen::VectorXf SimState(const Environment& env);

// Runs one episode from the environment's current state: before each action
// the observation and state, the action as stored (float32, which is what is
// done, so a replay from the file is exact), after it the reward (sparse, 1
// on the step that succeeds).
DemoRecord RecordEpisode(Environment& env, const std::function<Eigen::VectorXd(Environment&)>& policy, int demo);
DemoRecord RecordExpertEpisode(const Task& task, Environment& env, int demo);
// A hand episode (its environment and actions) re-simulated with observations
// rendered by `renderer`, in the calling thread's GL context.
DemoRecord RecordHandEpisode(const Task& task, const HandEpisode& episode, Renderer& renderer);

// The source of demos recorded by hand; any other source is the scripted
// expert's, and its files name the expert's version (Task::expert_version).
inline constexpr const char* kTeleoperationSource = "teleoperation";

}  // namespace pac
