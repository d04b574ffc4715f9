#pragma once
// Episodes as plain data: what one demonstration holds in memory, and a set
// of them as the prior's training takes it. datasets/ writes and reads them
// as HDF5 files (hdf5_dataset.h: ReadDemoSet); core/learn trains on them and
// knows nothing of files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/render/image.h"
#include "core/tasks/task.h"

namespace pac {

struct DemoRecord {
  EnvSpec env;
  int demo = -1;      // the expert's demo mode, -1 by hand
  bool success = false;
  nlohmann::json info = nlohmann::json::object();
  std::vector<Eigen::VectorXf> actions;  // one per step
  std::vector<float> rewards;
  std::vector<Eigen::VectorXf> states;
  std::vector<DepthImage> depth;         // empty where the task has none
  std::vector<RgbImage> rgb;
  std::vector<Eigen::VectorXf> obs_state;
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

}  // namespace pac
