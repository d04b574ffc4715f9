#pragma once
// The Posterior section (GUI thread): PAC-Bayes fine-tuning of the Prior
// section's checkpoint in a background thread (start, pause, resume: the
// same NesTrainer and RolloutPool as train-posterior, one worker so a core
// stays with the GUI), live curves over epochs of the empirical success,
// the bound estimate 1 - Maurer and the KL, the final guarantee once a
// 'bound --posterior' has finished; and the Samples view: K policies from
// the prior and K from the posterior rolled out in the environment on
// screen, drawn green (success) or red (failure) in the viewport; and the
// hard-environment finder: those K and K policies in each of a range of test
// environments, hardest for the prior first, a click opening one; and a
// posterior sample run live in the environment on screen, to take over from
// (a correction, saved by the Prior section, docs/TELEOP.md).
#include <Eigen/Core>
#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "ui/background_job.h"
#include "ui/takeover_job.h"
#include "ui/file_watch.h"
#include <vector>

#include "core/learn/posterior.h"
#include "core/pacbayes/nes.h"
#include "core/tasks/task_runner.h"

namespace pac {

class PosteriorPanel {
 public:
  // `folder`: a train-posterior folder to open with the Samples view on (empty: posterior_<task>).
  // `options`: the studio's task options (the rollouts build the same environments).
  // `find_hard_begin` < `find_hard_end`: scan those test environments at once and open the hardest.
  // `fine_tune_folder`: start fine-tuning into it at the first Draw (N and epochs > 0: those), as the button would.
  explicit PosteriorPanel(const std::string& folder = "", TaskOptions options = {}, std::int64_t find_hard_begin = 0,
                          std::int64_t find_hard_end = 0, std::string fine_tune_folder = "", int n_envs = 0, int epochs = 0);
  ~PosteriorPanel();
  bool open_at_start() const { return !folder_.empty() || !fine_tune_at_start_.empty(); }
  std::string folder() const { return out_; }  // the section's posterior folder (the planner's)
  // `prior_folder`: the Prior section's checkpoint folder.
  void Draw(TaskRunner& runner, const std::string& prior_folder);
  // Every frame, open or not: posts a posterior sample's computed run.
  void Update(TaskRunner& runner);
  // Runs a posterior sample here once the posterior is loaded and takes over
  // after `decisions` of them (as the button, the takeover automatic; tests).
  void TakeOverAtStart(int decisions) { takeover_at_start_ = decisions; }
  // The Samples view's episodes for the environment on screen (empty when off).
  std::vector<SampleDraw> Samples(const TaskSnapshot& snap);
  bool samples_on() const { return samples_on_; }
  bool show_prior() const { return show_prior_; }
  bool show_posterior() const { return show_posterior_; }
  // A test environment (of stream kTestStream) the user picked in the finder, once.
  std::optional<std::int64_t> TakeEnvironmentRequest();

 private:
  void StartTraining(const std::string& prior);
  void StartSamples(const TaskSnapshot& snap);
  void StartScan();
  void DrawFinder();
  void DrawTakeover(TaskRunner& runner);
  void StartTakeover(const EnvSpec& spec, int after);

  std::string folder_, task_, prior_folder_;
  std::string fine_tune_at_start_;  // cleared once started
  int fine_tune_n_envs_ = 0, fine_tune_epochs_ = 0;
  TaskOptions options_;
  char out_[512] = {};
  int n_envs_ = 100, epochs_ = 20;

  BackgroundJob train_job_{"posterior fine-tuning"};  // ui/background_job.h
  std::atomic<std::size_t> rollouts_done_{0}, rollouts_total_{0};
  std::mutex mu_;
  FileWatch history_watch_;  // the folder's posterior.json, reloaded when it changes and no job of ours runs
  std::vector<NesEpochStats> history_;  // guarded by mu_
  std::string status_;                  // guarded by mu_
  int epoch_ = 0, target_ = 0;          // guarded by mu_
  std::string guarantee_;               // the certificate's statement, while it verifies
  std::string guarantee_problem_;       // else why none is shown (a hash differs)
  std::optional<double> guaranteed_success_;  // the certificate's 1 - C_bound, for the curves
  std::uint64_t guarantee_epoch_ = ~0ull;
  FileWatch certificate_watch_;         // the folder's certificate.json and posterior.json,
  FileWatch guarantee_posterior_watch_;  // checked again when either changes (GUI thread only)

  // Samples view.
  bool samples_on_ = false, show_prior_ = true, show_posterior_ = true;
  int k_ = 10;
  BackgroundJob samples_job_{"samples view", BackgroundJob::Priority::kGui};
  std::vector<SampleDraw> samples_;  // guarded by mu_
  std::string samples_status_;       // guarded by mu_
  std::uint64_t samples_scene_ = ~0ull;
  int samples_epoch_ = -1, samples_k_ = 0;

  // Taking over from a posterior sample: z = mu + sigma eps, eps the latent
  // rollout gives the environment (eval's pairing); its decisions computed by
  // the job, posted by the GUI thread.
  TakeoverJob takeover_job_{"posterior sample"};
  int takeover_at_start_ = -1;

  // Hard-environment finder.
  int scan_begin_ = 0, scan_end_ = 50;
  bool scan_at_start_ = false, open_hardest_ = false;
  BackgroundJob scan_job_{"hard-environment finder"};
  std::atomic<std::size_t> scan_done_{0}, scan_total_{0};
  std::vector<EnvComparison> hard_;  // guarded by mu_
  int hard_k_ = 0;                   // guarded by mu_: the K they were counted with
  std::string scan_status_;          // guarded by mu_
  std::optional<std::int64_t> env_request_;  // guarded by mu_
};

}  // namespace pac
