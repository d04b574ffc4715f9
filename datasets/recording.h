#pragma once
// Recording demonstrations into datasets, for the scripted expert (collect),
// the studio's recording workflow and headless teleoperation alike.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/tasks/episode.h"
#include "core/tasks/operator.h"
#include "core/tasks/task.h"
#include "core/tasks/task_runner.h"
#include "datasets/hdf5_dataset.h"

namespace pac {

struct RecordingPlan {
  std::string task = "push-easy";
  TaskOptions options;
  std::uint64_t seed = 0;
  std::int64_t env_begin = 0, env_end = 10;  // environments [begin, end)
  int per_env = 2;
  bool keep_failed = false;  // failed episodes are written too (success = 0)
  std::string source = kTeleoperationSource;  // or kOperatorSource; "scripted expert", "benchmark": the expert's demos
  // The simulated operator's configuration and seed (source kOperatorSource):
  // /data's env_args records them, and a file resumed must hold the same.
  nlohmann::json operator_args;
  std::filesystem::path file;
  bool resume = false;       // the file may exist: add to it
};

// Whether demos of `source` are the scripted expert's (not a person's or the simulated operator's).
bool ExpertSource(const std::string& source);
// /data's env_args for a plan: task, task config, seeds, range, source, software version (and the expert's version).
nlohmann::json RecordingEnvArgs(const RecordingPlan& plan);
// Creates the plan's file, or opens it to add to when resuming (it must hold
// the same task); throws UsageError naming the file otherwise, and for a plan
// on the training or the test stream (demonstrations there are refused).
Dataset OpenForRecording(const RecordingPlan& plan);

// The recording workflow's bookkeeping: which environment is next (each gets
// per_env kept demos; resuming skips the ones the file already fills),
// saving finished episodes, discarding the last one, skipping ahead.
class DemoRecorder {
 public:
  explicit DemoRecorder(RecordingPlan plan);
  const RecordingPlan& plan() const { return plan_; }
  const Dataset& dataset() const { return data_; }

  // The environment to record next; none once every one has its demos.
  std::optional<std::int64_t> current_env() const;
  int kept_in(std::int64_t env) const;
  int kept() const;                    // demos of the plan's environments in the file
  int target() const { return static_cast<int>((plan_.env_end - plan_.env_begin) * plan_.per_env); }
  int saved_this_session() const { return saved_; }

  // Re-simulates the episode with observations and writes it if it succeeded
  // (or failures are kept); returns whether it was written.
  bool Save(const Task& task, const HandEpisode& episode, Renderer& renderer);
  // Deletes the last demo this session wrote (compacting the file); false if none.
  bool DiscardLast();
  // Moves on to the next environment even if this one is not full.
  void SkipEnvironment();

 private:
  void Count();
  RecordingPlan plan_;
  Dataset data_;
  std::map<std::int64_t, int> kept_;  // per environment, this plan's seed
  std::int64_t cursor_ = 0;           // no environment before it is recorded
  std::vector<std::string> written_;  // demo names written this session, in order
  int saved_ = 0;
};

}  // namespace pac
