#pragma once
// The Prior section (GUI thread): train the cVAE prior on a dataset in a
// background thread (start, pause, resume; the job resumes from its folder's
// checkpoint), live curves of the losses, an evaluation on held-out
// environments in another thread with a progress bar, and the latent
// explorer: z from N(0, I) or set by sliders, decoded live for the
// environment on screen (grasp: a gripper marker in the viewport; push and
// nav: the prior rolled out from the environment's start in a worker thread,
// its path drawn green on success, red on failure). Taking over (push, nav;
// docs/TELEOP.md): the explorer's policy runs live in the environment on
// screen until a device moves or the button is pressed; a correction that
// ends in success is saved into the section's dataset, and retraining
// fine-tunes the checkpoint on demos plus corrections, then compares the
// validation success before and after.
#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "ui/background_job.h"
#include "ui/takeover_job.h"
#include "ui/file_watch.h"
#include <vector>

#include "core/learn/prior.h"
#include "core/render/renderer.h"
#include "core/tasks/task_runner.h"

namespace pac {

// What the explorer shows for the current z and environment.
struct ExplorerView {
  std::optional<Eigen::VectorXd> grasp;  // grasp: the decoded (x, y, z, yaw)
  std::vector<Eigen::Vector3d> path;     // push, nav: the end effector's (base's) path, start to end
  bool success = false;                  // of that rollout
  bool rolling = false;                  // a rollout for newer settings is running (the path is the last one's)
};

class PriorPanel {
 public:
  // `folder`: a checkpoint folder to start from, its explorer on (empty: prior_<task>).
  // `options`: the studio's task options (the explorer's rollouts build the same environments).
  // `train_folder`: start training into it at the first Draw (to `train_epochs` if > 0), as the button would.
  explicit PriorPanel(const std::string& folder = "", TaskOptions options = {}, std::string train_folder = "", int train_epochs = 0);
  // Starts the evaluation on `count` validation environments as soon as the
  // folder holds a checkpoint, as the button would (tests, scripts).
  void EvaluateAtStart(int count) { evaluate_at_start_ = count; }
  // Runs the explorer's policy here once a checkpoint is loaded and takes
  // over after `decisions` of them (as the button, with the takeover
  // automatic); with retrain_epochs > 0, a saved correction starts the
  // retraining at once, for that many epochs (tests, scripts).
  void TakeOverAtStart(int decisions, int retrain_epochs) {
    takeover_at_start_ = decisions;
    retrain_at_start_ = retrain_epochs;
  }
  ~PriorPanel();
  bool open_at_start() const { return !folder_.empty() || !train_at_start_.empty(); }

  void Draw(TaskRunner& runner, const std::string& dataset_default);
  // Every frame, open or not: posts a computed takeover, saves finished corrections.
  // `dataset_default`: the file a correction is saved into while the section's field was never shown.
  void Update(TaskRunner& runner, const std::string& dataset_default);
  // The explorer's view for the environment on screen: `observation` is the
  // task camera's images as the policy sees them (grasp decodes it at once;
  // push and nav roll out `snap.spec` in the worker and return its last path).
  ExplorerView Explore(const TaskSnapshot& snap, const Observation& observation);
  bool exploring() const { return explore_ && policy_.has_value(); }
  std::string folder() const { return out_; }  // the checkpoint folder in the section

 private:
  // Trains into out_ (from scratch or resuming); with `from`, fine-tunes that
  // folder's prior into out_ on demos plus corrections, then evaluates both
  // on the validation environments and switches the section to out_.
  void StartTraining(const std::string& task, const std::string& from = "");
  void StartEvaluation(const std::string& task);
  void StartTakeover(const EnvSpec& spec);
  void LoadPolicy();
  // The explorer's rollouts (push, nav): a thread with its own GL context.
  void RolloutWorker(std::stop_token stop);

  std::string folder_;
  TaskOptions options_;
  std::string train_at_start_;  // cleared once started
  int train_at_start_epochs_ = 0;
  char dataset_[512] = {}, out_[512] = {};
  int epochs_ = PriorTrainingConfig{}.epochs, seed_ = 0;
  float kl_weight_ = static_cast<float>(PriorTrainingConfig{}.kl_weight);
  bool rotate_augment_ = PriorTrainingConfig{}.rotate_augment;  // grasp only: docs/LEARNING.md
  std::string task_;
  // The task's: whether training may turn samples (grasp), and whether an
  // episode is one decision, decoded and drawn as a marker (grasp), rather
  // than a path rolled out (push, nav).
  bool rotation_symmetric_ = false, one_decision_ = false;

  // Training job (its thread owns the trainer; ui/background_job.h).
  BackgroundJob train_job_{"prior training"};
  mutable std::mutex mu_;
  FileWatch history_watch_;  // the folder's prior.json, reloaded when it changes and no job of ours runs
  std::vector<EpochStats> history_;  // guarded by mu_
  std::string status_;               // guarded by mu_
  int epoch_ = 0, target_epochs_ = 0;  // guarded by mu_
  std::uint64_t loaded_epoch_ = ~0ull;
  int retrain_epochs_ = 20;
  std::string switch_to_;            // guarded by mu_: the folder the section shows once retraining ends
  std::string comparison_;           // guarded by mu_: validation success before and after retraining

  // Evaluation job.
  BackgroundJob eval_job_{"prior evaluation"};
  std::atomic<int> eval_done_{0}, eval_success_{0};
  int eval_count_ = 20;
  int evaluate_at_start_ = 0;  // cleared once started

  // Explorer.
  bool explore_ = false;
  std::optional<PriorPolicy> policy_;
  std::vector<float> z_;
  std::uint64_t z_draws_ = 0;
  std::optional<Eigen::VectorXd> cached_;
  std::uint64_t cached_scene_ = 0;
  std::vector<float> cached_z_;
  std::uint64_t cached_epoch_ = ~0ull;

  // The explorer's rollout requests and results (guarded by roll_mu_).
  struct RolloutRequest {
    EnvSpec spec;
    std::vector<float> z;
    std::string folder;
    std::uint64_t epoch = 0;
  };
  std::mutex roll_mu_;
  std::condition_variable_any roll_cv_;
  std::optional<RolloutRequest> roll_request_;
  std::uint64_t roll_wanted_ = 0, roll_done_ = 0;  // request generations
  ExplorerView roll_view_;
  std::string roll_status_;
  // Taking over: the policy's decisions computed in a thread (its own GL
  // context), posted to the runner by the GUI thread (Update).
  TakeoverJob takeover_job_{"prior"};
  int takeover_after_ = -1;                    // decisions before the automatic takeover; -1: a device or the button
  int takeover_at_start_ = -1, retrain_at_start_ = 0;
  int corrections_saved_ = 0;
  std::deque<HandEpisode> corrections_;        // finished, successful, waiting for save_job_ (GUI thread)
  std::atomic<bool> correction_saved_{false};  // set by save_job_
  BackgroundJob save_job_{"correction", BackgroundJob::Priority::kGui};

  std::jthread roll_thread_;  // last: joined before the members it uses go
};

}  // namespace pac
