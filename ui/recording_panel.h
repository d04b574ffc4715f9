#pragma once
// The recording workflow (GUI thread): a task's environments [begin, end)
// of the seed, K demos each, recorded by hand into a dataset; start, pause,
// stop, discard the last, re-record it, skip to the next environment;
// progress, elapsed time, demos per minute; an existing file is resumed.
// Finished episodes come from the TaskRunner and are re-simulated with
// observations and written by a background job (ui/background_job.h) with
// its own GL context, one at a time, the GUI thread drawing on meanwhile.
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/render/renderer.h"
#include "core/tasks/task_runner.h"
#include "datasets/recording.h"
#include "ui/background_job.h"

namespace pac {

struct RecordingDefaults {
  std::string file;            // empty: demos_<task>.hdf5 in the working folder
  std::int64_t env_begin = 0, env_end = 10;
  int per_env = 0;             // 0: the task's (grasp 5, push 2, nav 2)
  bool keep_failed = false;
  bool start = false;          // start recording at once (tests, scripts)
};

class RecordingPanel {
 public:
  explicit RecordingPanel(const RecordingDefaults& defaults);

  // The section's widgets; `seed` and `options` are the task controls'.
  void Draw(TaskRunner& runner, const TaskSnapshot& snap, std::uint64_t seed, const TaskOptions& options);
  // Every frame: saves finished episodes, prepares the next environment.
  void Update(TaskRunner& runner, const TaskSnapshot& snap, std::uint64_t seed, const TaskOptions& options);
  // The record button of a device: start, or stop.
  void Toggle(TaskRunner& runner, std::uint64_t seed, const TaskOptions& options);

  bool active() const { return recorder_ != nullptr; }
  std::string file() const { return file_; }
  // Bumped whenever this panel changes the file (the dataset panel reloads).
  std::uint64_t file_version() const { return file_version_; }

 private:
  void Start(TaskRunner& runner, std::uint64_t seed, const TaskOptions& options);
  void Stop(TaskRunner& runner);
  void Next(TaskRunner& runner, const TaskSnapshot& snap);
  bool FinishSave();

  char file_[512] = {};
  int begin_ = 0, end_ = 10, per_env_ = 0;
  bool keep_failed_ = false, start_pending_ = false;
  std::string task_;  // the task the fields were filled for
  std::unique_ptr<DemoRecorder> recorder_;
  std::chrono::steady_clock::time_point started_;
  std::string last_, error_;
  bool last_success_ = false;
  std::uint64_t file_version_ = 0;
  std::int64_t posted_env_ = -1;  // the environment the last kSample asked for
  // Saving: finished episodes wait in pending_ (GUI thread); the job's
  // result comes back through save_result_.
  struct SaveResult {
    std::string episode, error;
    bool success = false, saved = false;
  };
  std::deque<HandEpisode> pending_;
  std::mutex save_mu_;
  std::optional<SaveResult> save_result_;  // guarded by save_mu_
  BackgroundJob save_job_{"recording", BackgroundJob::Priority::kGui};     // last: joined before the recorder it uses goes
};

}  // namespace pac
