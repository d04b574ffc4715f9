#include "ui/prior_panel.h"

#include <imgui.h>

#include "ui/curves.h"

#include <algorithm>
#include <cfloat>
#include <cstdio>

#include "core/learn/rollout_pool.h"
#include "core/learn/takeover.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/log.h"
#include "core/util/rng.h"
#include "datasets/hdf5_dataset.h"
#include "datasets/recording.h"

namespace pac {
namespace {

// The prior in `folder` on `count` validation environments (stream 3, one z
// per episode, as 'rollout --policy prior --seed 3'), on one worker: a core
// stays with the GUI. `each(success)` as each episode ends; returns the successes.
int EvaluateOnValidation(const std::string& folder, int count, const TaskOptions& options, const std::string& task,
                         const std::atomic<bool>* cancel, const std::function<void(bool)>& each = {}) {
  RolloutPool pool(folder, kValidStream, 1, options, task);
  std::vector<CostQuery> queries;
  for (int i = 0; i < count; ++i) queries.push_back({i, EpisodeLatent(kValidStream, i, pool.latent_dim())});
  std::atomic<int> successes{0};
  EpisodeHooks hooks;
  hooks.end = [&](std::size_t, Environment& env, Renderer&) {
    successes += env.success() ? 1 : 0;
    if (each) each(env.success());
  };
  pool.Run(queries, cancel, {}, hooks);
  return successes;
}

}  // namespace

PriorPanel::PriorPanel(const std::string& folder, TaskOptions options, std::string train_folder, int train_epochs)
    : folder_(folder), options_(std::move(options)), train_at_start_(std::move(train_folder)), train_at_start_epochs_(train_epochs),
      explore_(!folder.empty()) {}

PriorPanel::~PriorPanel() {
  // Stop and join the jobs here, while the members they use still exist.
  for (BackgroundJob* j : {&train_job_, &eval_job_, &save_job_}) j->Stop();
  takeover_job_.Stop();
  roll_thread_.request_stop();
  roll_cv_.notify_all();
  for (std::jthread* t : {&roll_thread_}) {
    if (t->joinable()) t->join();
  }
}

void PriorPanel::StartTraining(const std::string& task, const std::string& from) {
  if (train_job_.running()) return;
  PriorTrainingConfig config;
  config.epochs = from.empty() ? epochs_ : retrain_epochs_;
  config.seed = static_cast<std::uint64_t>(seed_);
  config.kl_weight = kl_weight_;
  config.rotate_augment = rotate_augment_;  // the trainer keeps it only for a rotation-symmetric task
  config.threads = 1;  // a core stays with the GUI and the simulation
  if (!from.empty()) {
    config.init_from = from;
    config.kl_anneal_epochs = 0;  // the prior's lambda was ramped up already
  }
  const std::string dataset = dataset_, out = out_;
  const int compare_on = eval_count_;
  train_job_.Start([this, config, dataset, out, task, from, compare_on](BackgroundJob::Control& job) {
    try {
      const DemoSet demos = ReadDemoSet(dataset, config.seed, config.valid_fraction, CorrectionFilter::kInclude);
      PriorTrainer t(demos, out, config);
      if (t.arch().task != task) throw PriorError("dataset " + dataset + " holds " + t.arch().task + " demos, not " + task);
      {
        std::lock_guard lock(mu_);
        history_ = t.history();
        epoch_ = t.epoch();
        target_epochs_ = t.epochs();
        status_ = t.epoch() > 0 ? "resumed after epoch " + std::to_string(t.epoch()) : (from.empty() ? "training" : "retraining " + from);
        comparison_.clear();
      }
      LogInfo("prior: training " + out + " on " + dataset + (from.empty() ? "" : ", fine-tuning " + from));  // (the trainer logs a resume itself)
      while (!t.done() && !job.cancelled()) {
        job.Progress(t.epoch(), t.epochs(), "epoch " + std::to_string(t.epoch() + 1) + " of " + std::to_string(t.epochs()));
        if (!t.RunEpoch(job.cancel_flag())) break;
        LogInfo("prior: epoch " + std::to_string(t.epoch()) + " of " + std::to_string(t.epochs()) + " saved in " + out);
        std::lock_guard lock(mu_);
        history_ = t.history();
        epoch_ = t.epoch();
      }
      {
        std::lock_guard lock(mu_);
        status_ = t.done() ? "done: " + std::to_string(t.epoch()) + " epochs" : "paused after epoch " + std::to_string(t.epoch());
      }
      if (t.done() && !from.empty()) {
        // The same validation environments and latents for both: the change is the retraining's.
        const int corrections = demos.source.contains("corrections") ? demos.source["corrections"].value("in_file", 0) : 0;
        job.Progress(t.epochs(), t.epochs(), "validation success before and after");
        const int before = EvaluateOnValidation(from, compare_on, options_, task, job.cancel_flag());
        const int after = EvaluateOnValidation(out, compare_on, options_, task, job.cancel_flag());
        char b[160];
        std::snprintf(b, sizeof b, "validation success on %d environments: before %d, after %d", compare_on, before, after);
        LogInfo("prior: retrained " + from + " into " + out + " on demos and " + std::to_string(corrections) + " corrections; " + b);
        std::lock_guard lock(mu_);
        comparison_ = b;
        switch_to_ = out;
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(mu_);
      status_ = e.what();
      LogError(std::string("prior: ") + e.what());
    }
  });
}

void PriorPanel::StartTakeover(const EnvSpec& spec) {
  if (takeover_job_.running() || !policy_) return;
  Eigen::VectorXd z(static_cast<Eigen::Index>(z_.size()));
  for (std::size_t d = 0; d < z_.size(); ++d) z[static_cast<Eigen::Index>(d)] = z_[d];
  const std::string folder = out_;
  takeover_job_.Start([folder, z] { return PriorTakeoverPolicy(folder, z); }, spec, takeover_after_, options_);
}

void PriorPanel::Update(TaskRunner& runner, const std::string& dataset_default) {
  if (task_.empty()) std::snprintf(dataset_, sizeof dataset_, "%s", dataset_default.c_str());  // never drawn: the Draw default
  if (const auto ready = takeover_job_.TakeReady()) {
    runner.Post(*ready);
    LogInfo("prior: the policy drives environment " + std::to_string(ready->spec.index) +
            (ready->takeover_after >= 0 ? " until decision " + std::to_string(ready->takeover_after) : std::string()) +
            "; a device's motion or 'Take over now' hands it to you");
  }
  for (HandEpisode& e : runner.TakeEpisodes(TaskRunner::Which::kCorrections)) {
    const std::string where = "environment " + std::to_string(e.spec.index) + " (taken over at decision " + std::to_string(e.takeover_step) + ")";
    if (!e.success) {
      LogInfo("prior: the correction in " + where + " failed; not kept, as no failed hand demo is");
    } else if (dataset_[0] == '\0') {
      LogError("prior: the correction in " + where + " has no file: open the Prior section, whose dataset field names it");
    } else {
      corrections_.push_back(std::move(e));
    }
  }
  // A saved correction, and the retraining --retrain-epochs asked for.
  if (!save_job_.running() && correction_saved_.exchange(false)) {
    ++corrections_saved_;
    if (retrain_at_start_ > 0 && !train_job_.running()) {
      retrain_epochs_ = retrain_at_start_;
      retrain_at_start_ = 0;
      const std::string from = out_;
      std::snprintf(out_, sizeof out_, "%s", (from + "-corrected").c_str());
      StartTraining(runner.task().name(), from);
    }
  }
  if (save_job_.running() || corrections_.empty()) return;
  // Re-simulated with observations and written off the GUI thread, one at a time.
  RecordingPlan plan;
  const HandEpisode e = std::move(corrections_.front());
  corrections_.pop_front();
  plan.task = runner.task().name();
  plan.options = options_;
  plan.seed = e.spec.seed;
  plan.env_begin = e.spec.index;
  plan.env_end = e.spec.index + 1;
  plan.per_env = 1000000;  // corrections have no quota
  plan.file = dataset_;
  plan.resume = true;
  save_job_.Start([this, plan, e](BackgroundJob::Control&) {
    const std::string where = "environment " + std::to_string(e.spec.index) + " (taken over at decision " + std::to_string(e.takeover_step) + ")";
    try {
      EglContext context;
      Renderer renderer;
      DemoRecorder recorder(plan);
      recorder.Save(*MakeTask(plan.task, plan.options), e, renderer);
      const auto& demos = recorder.dataset().demos();
      const auto held = std::count_if(demos.begin(), demos.end(), [](const DemoSummary& d) { return d.correction(); });
      LogInfo("prior: correction saved to " + plan.file.string() + " as " + demos.back().name + ", " + where + "; the file holds " +
              std::to_string(held) + " corrections");
      correction_saved_ = true;
    } catch (const std::exception& ex) {
      LogError("prior: the correction in " + where + " could not be saved: " + ex.what());
    }
  });
}

void PriorPanel::LoadPolicy() {
  try {
    policy_.emplace(PriorPolicy::Load(out_));
    if (z_.size() != static_cast<std::size_t>(policy_->arch().latent_dim)) z_.assign(static_cast<std::size_t>(policy_->arch().latent_dim), 0.0f);
    cached_.reset();
  } catch (const std::exception& e) {
    policy_.reset();
    LogError(std::string("latent explorer: ") + e.what());
  }
}

void PriorPanel::StartEvaluation(const std::string& task) {
  if (eval_job_.running()) return;
  const std::string out = out_;
  const int count = eval_count_;
  eval_done_ = 0;
  eval_success_ = 0;
  // Its thread's lowered priority passes to its pool's worker, created from there.
  eval_job_.Start([this, out, count, task](BackgroundJob::Control& job) {
    try {
      // The one rollout path, as 'rollout --policy prior --seed 3': the
      // validation stream (where a person chooses settings, never the test
      // stream), one z per episode, the prior's options unless the studio
      // names others; on the studio's task (the prior's, or one it can run on).
      EvaluateOnValidation(out, count, options_, task, job.cancel_flag(), [&](bool success) {
        eval_success_ += success ? 1 : 0;
        job.Progress(++eval_done_, count);
      });
      LogInfo("prior: " + std::to_string(eval_success_.load()) + " of " + std::to_string(eval_done_.load()) +
              " validation environments succeeded (stream 3, one z per episode, as 'rollout --policy prior')");
    } catch (const std::exception& e) {
      LogError(std::string("prior evaluation: ") + e.what());
    }
  });
}

void PriorPanel::Draw(TaskRunner& runner, const std::string& dataset_default) {
  const std::string task = runner.task().name();
  if (task != task_) {
    std::snprintf(dataset_, sizeof dataset_, "%s", dataset_default.c_str());
    std::snprintf(out_, sizeof out_, "%s", folder_.empty() || !task_.empty() ? ("prior_" + task).c_str() : folder_.c_str());
    task_ = task;
    rotation_symmetric_ = runner.task().rotation_symmetric();
    one_decision_ = runner.task().one_decision();
    policy_.reset();
    loaded_epoch_ = ~0ull;
  }
  if (!train_at_start_.empty()) {
    std::snprintf(out_, sizeof out_, "%s", train_at_start_.c_str());
    if (train_at_start_epochs_ > 0) epochs_ = std::clamp(train_at_start_epochs_, 1, 100000);
    train_at_start_.clear();
    StartTraining(task);
  }
  {
    // A retraining finished: the section shows the retrained prior.
    std::lock_guard lock(mu_);
    if (!switch_to_.empty() && !train_job_.running()) {
      std::snprintf(out_, sizeof out_, "%s", switch_to_.c_str());
      switch_to_.clear();
      policy_.reset();
      loaded_epoch_ = ~0ull;
    }
  }
  const bool busy = train_job_.running();
  if (busy) ImGui::BeginDisabled();
  ImGui::SetNextItemWidth(-60);
  ImGui::InputText("dataset", dataset_, sizeof dataset_);
  ImGui::SetNextItemWidth(-60);
  ImGui::InputText("folder", out_, sizeof out_);
  ImGui::SetNextItemWidth(80);
  ImGui::InputInt("epochs", &epochs_, 0);
  epochs_ = std::clamp(epochs_, 1, 100000);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(60);
  ImGui::InputFloat("lambda", &kl_weight_, 0, 0, "%.3f");
  kl_weight_ = std::clamp(kl_weight_, 0.0f, 100.0f);
  if (rotation_symmetric_) {
    ImGui::Checkbox("turn samples about the camera's axis", &rotate_augment_);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("each sample turned by a random angle about the camera's axis, image and grasp together");
  }
  if (busy) ImGui::EndDisabled();
  if (!busy) {
    if (ImGui::Button("Train / resume", ImVec2(-1, 0))) StartTraining(task);
  } else if (ImGui::Button("Pause", ImVec2(-1, 0))) {
    train_job_.Cancel();  // the epoch in flight is dropped; Resume starts from the last checkpoint
  }
  // A folder's curves, when no job of this panel writes it.
  if (!busy && history_watch_.Changed(std::filesystem::path(out_) / "prior.json")) {
    try {
      auto saved = ReadPriorHistory(out_);
      std::lock_guard lock(mu_);
      history_ = std::move(saved);
    } catch (const std::exception& e) {
      LogError(e.what());
    }
  }
  std::vector<EpochStats> h;
  std::string status;
  int epoch = 0, target = 0;
  {
    std::lock_guard lock(mu_);
    h = history_;
    status = status_;
    epoch = epoch_;
    target = target_epochs_;
  }
  if (target > 0) {
    char label[64];
    std::snprintf(label, sizeof label, "epoch %d of %d", epoch, target);
    ImGui::ProgressBar(static_cast<float>(epoch) / static_cast<float>(target), ImVec2(-1, 0), label);
  }
  if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
  if (!h.empty()) {
    const auto& last = h.back();
    ImGui::Text("train %.3f  valid %.3f  KL %.2f nats  %.0f samples/s", last.reconstruction, last.valid_reconstruction, last.kl,
                last.samples_per_second);
    // The section names the plots: no titles.
    PlotSpec loss = PriorLossPlot(h, task), kl = PriorKlPlot(h);
    loss.title.clear();
    kl.title.clear();
    PlotWidget("##prior_loss", loss, 170.0f);
    PlotWidget("##prior_kl", kl, 110.0f);
  }
  // Evaluation on held-out environments.
  const bool have_checkpoint = std::filesystem::exists(std::filesystem::path(out_) / "prior.json");
  if (evaluate_at_start_ > 0 && have_checkpoint && !eval_job_.running()) {
    eval_count_ = evaluate_at_start_;
    evaluate_at_start_ = 0;
    StartEvaluation(task);
  }
  // Decided once: the click below starts the job and changes eval_job_.running().
  const bool eval_blocked = !have_checkpoint || eval_job_.running();
  if (eval_blocked) ImGui::BeginDisabled();
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("##evaln", &eval_count_, 0);
  eval_count_ = std::clamp(eval_count_, 1, 10000);
  ImGui::SameLine();
  if (ImGui::Button("Evaluate on validation envs", ImVec2(-1, 0))) StartEvaluation(task);
  if (eval_blocked) ImGui::EndDisabled();
  if (eval_done_ > 0 || eval_job_.running()) {
    char label[64];
    std::snprintf(label, sizeof label, "%d / %d, success %d", eval_done_.load(), eval_count_, eval_success_.load());
    ImGui::ProgressBar(static_cast<float>(eval_done_) / static_cast<float>(eval_count_), ImVec2(-1, 0), label);
  }
  // Retraining on demos plus the corrections taken over (docs/TELEOP.md).
  const bool retrain_blocked = !have_checkpoint || train_job_.running();
  if (retrain_blocked) ImGui::BeginDisabled();
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("##retrain_epochs", &retrain_epochs_, 0);
  retrain_epochs_ = std::clamp(retrain_epochs_, 1, 100000);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("epochs of fine-tuning");
  ImGui::SameLine();
  if (ImGui::Button("Retrain on demos + corrections", ImVec2(-1, 0))) {
    const std::string from = out_;
    std::snprintf(out_, sizeof out_, "%s", (from + "-corrected").c_str());
    StartTraining(task, from);
  }
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("fine-tunes this checkpoint into FOLDER-corrected on the dataset's demos and corrections, then compares the success on the validation environments before and after");
  }
  if (retrain_blocked) ImGui::EndDisabled();
  {
    std::lock_guard lock(mu_);
    if (!comparison_.empty()) ImGui::TextWrapped("retrained: %s", comparison_.c_str());
  }
  // The latent explorer.
  ImGui::Checkbox("latent explorer", &explore_);
  if (explore_) {
    if (have_checkpoint && static_cast<std::uint64_t>(epoch) != loaded_epoch_) {
      LoadPolicy();  // the newest weights, as training goes on
      loaded_epoch_ = static_cast<std::uint64_t>(epoch);
    }
    if (!policy_) {
      ImGui::TextDisabled("no checkpoint in %s yet", out_);
    } else {
      if (ImGui::Button("Sample z ~ N(0, I)", ImVec2(-60, 0))) {
        Rng rng(DeriveSeed(static_cast<std::uint64_t>(seed_), ++z_draws_, HashString("explorer")));
        for (auto& v : z_) v = static_cast<float>(rng.Normal());
      }
      ImGui::SameLine();
      if (ImGui::Button("Zero", ImVec2(-1, 0))) std::fill(z_.begin(), z_.end(), 0.0f);
      for (std::size_t d = 0; d < z_.size(); ++d) {
        ImGui::SetNextItemWidth(-30);
        ImGui::SliderFloat(("z" + std::to_string(d)).c_str(), &z_[d], -3.0f, 3.0f, "%.2f");
      }
      if (!one_decision_) {
        // Taking over: the policy live in the environment on screen, until a device moves.
        TaskSnapshot snap;
        runner.Sync(snap);
        if (takeover_at_start_ >= 0 && !snap.busy && snap.pending_intents == 0) {
          // The latent 'teleop --takeover-at' and 'rollout --policy prior' give this environment.
          const Eigen::VectorXd z = EpisodeLatent(snap.spec.seed, snap.spec.index, static_cast<int>(z_.size()));
          for (std::size_t d = 0; d < z_.size(); ++d) z_[d] = static_cast<float>(z[static_cast<Eigen::Index>(d)]);
          takeover_after_ = takeover_at_start_;
          takeover_at_start_ = -1;
          StartTakeover(snap.spec);
        }
        if (snap.policy_running) {
          ImGui::TextWrapped("the %s drives: decision %d. Move the SpaceMouse or a jog key, or:", snap.policy_kind.c_str(), snap.replay_step);
          if (ImGui::Button("Take over now", ImVec2(-1, 0))) runner.Post({TaskIntent::Type::kTakeOver});
        } else if (snap.takeover_step >= 0 && snap.recording) {
          ImGui::TextWrapped("you drive (taken over at decision %d): a success is saved to %s as a correction", snap.takeover_step, dataset_);
        } else {
          const bool computing = takeover_job_.running();
          if (computing) ImGui::BeginDisabled();
          if (ImGui::Button("Run it here; take over", ImVec2(-1, 0))) {
            takeover_after_ = -1;
            StartTakeover(snap.spec);
          }
          if (ImGui::IsItemHovered()) ImGui::SetTooltip("the prior with this z drives the environment on screen live; a device's motion takes over, and a success is saved as a correction");
          if (computing) ImGui::EndDisabled();
        }
        if (const std::string said = takeover_job_.status(); !said.empty()) ImGui::TextDisabled("%s", said.c_str());
        if (corrections_saved_ > 0) ImGui::Text("%d corrections saved this session", corrections_saved_);
        std::lock_guard lock(roll_mu_);
        const bool rolling = roll_done_ != roll_wanted_;
        ImGui::TextWrapped("%s%s", roll_status_.empty() ? "" : roll_status_.c_str(), rolling ? (roll_status_.empty() ? "rolling out..." : " (rolling out...)") : "");
      } else if (cached_) {
        const Eigen::VectorXd& a = *cached_;
        std::string text = "decoded:";
        for (Eigen::Index k = 0; k < a.size(); ++k) {
          char b[32];
          std::snprintf(b, sizeof b, " %.3f", a[k]);
          text += b;
        }
        ImGui::TextWrapped("%s", text.c_str());
      }
    }
  }
}

ExplorerView PriorPanel::Explore(const TaskSnapshot& snap, const Observation& observation) {
  if (!explore_ || !policy_ || policy_->arch().task != task_) return {};
  if (one_decision_) {
    if (observation.depth.width == 0) return {};
    // Decode again only when the environment, z or the weights change.
    if (!cached_ || cached_scene_ != snap.scene_version || cached_z_ != z_ || cached_epoch_ != loaded_epoch_) {
      Eigen::VectorXd z(static_cast<Eigen::Index>(z_.size()));
      for (std::size_t d = 0; d < z_.size(); ++d) z[static_cast<Eigen::Index>(d)] = z_[d];
      try {
        cached_ = policy_->Act(observation, z);
      } catch (const std::exception& e) {
        LogError(std::string("latent explorer: ") + e.what());
        explore_ = false;
        return {};
      }
      cached_scene_ = snap.scene_version;
      cached_z_ = z_;
      cached_epoch_ = loaded_epoch_;
    }
    ExplorerView v;
    v.grasp = cached_;
    return v;
  }
  // Push and nav: a rollout from the environment's start, in the worker.
  if (cached_scene_ != snap.scene_version || cached_z_ != z_ || cached_epoch_ != loaded_epoch_) {
    cached_scene_ = snap.scene_version;
    cached_z_ = z_;
    cached_epoch_ = loaded_epoch_;
    {
      std::lock_guard lock(roll_mu_);
      roll_request_ = RolloutRequest{snap.spec, z_, out_, loaded_epoch_};
      ++roll_wanted_;
    }
    if (!roll_thread_.joinable()) roll_thread_ = std::jthread([this](std::stop_token st) { RolloutWorker(st); });
    roll_cv_.notify_all();
  }
  std::lock_guard lock(roll_mu_);
  ExplorerView v = roll_view_;
  v.rolling = roll_done_ != roll_wanted_;
  return v;
}

void PriorPanel::RolloutWorker(std::stop_token stop) {
  try {
    EglContext context;  // this thread's own GL context and renderer
    Renderer renderer;
    std::optional<PriorPolicy> prior;
    std::string loaded_folder;
    std::uint64_t loaded_epoch = ~0ull;
    while (!stop.stop_requested()) {
      RolloutRequest req;
      std::uint64_t generation = 0;
      {
        std::unique_lock lock(roll_mu_);
        roll_cv_.wait(lock, stop, [&] { return roll_request_.has_value(); });
        if (stop.stop_requested()) return;
        req = std::move(*roll_request_);
        roll_request_.reset();
        generation = roll_wanted_;
      }
      std::string status;
      ExplorerView view;
      try {
        if (!prior || req.folder != loaded_folder || req.epoch != loaded_epoch) {
          prior.emplace(PriorPolicy::Load(req.folder));
          loaded_folder = req.folder;
          loaded_epoch = req.epoch;
        }
        const auto task = MakeTask(req.spec.task, options_);
        auto env = task->Make(req.spec, &renderer);
        Eigen::VectorXd z(static_cast<Eigen::Index>(req.z.size()));
        for (std::size_t d = 0; d < req.z.size(); ++d) z[static_cast<Eigen::Index>(d)] = req.z[d];
        // A newer request (another z, environment or checkpoint) abandons this one.
        const EpisodeTrace trace = RunEpisode(*env, [&](const Observation& o) { return prior->Act(o, z); }, [&] {
          std::lock_guard lock(roll_mu_);
          return stop.stop_requested() || roll_wanted_ != generation;
        });
        if (!trace.finished) continue;
        view.path = trace.path;
        view.success = trace.success;
        char b[96];
        std::snprintf(b, sizeof b, "rollout: %s after %d decisions (cost %.3f)", trace.success ? "success" : "failure", trace.decisions, trace.cost);
        status = b;
        LogInfo("latent explorer: " + req.spec.task + " environment " + std::to_string(req.spec.index) + " of seed " +
                std::to_string(req.spec.seed) + ", " + status);
      } catch (const std::exception& e) {
        status = std::string("rollout failed: ") + e.what();
        LogError("latent explorer: " + status);
      }
      std::lock_guard lock(roll_mu_);
      roll_view_ = std::move(view);
      roll_status_ = status;
      roll_done_ = generation;
    }
  } catch (const std::exception& e) {
    LogError(std::string("latent explorer: no GL context for rollouts: ") + e.what());
  }
}

}  // namespace pac
