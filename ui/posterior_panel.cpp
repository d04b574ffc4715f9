#include "ui/posterior_panel.h"

#include <imgui.h>

#include "ui/curves.h"
#include "ui/widgets.h"

#include <algorithm>
#include <cfloat>
#include <cstdio>
#include <fstream>

#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/learn/takeover.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/log.h"
#include "core/util/progress_line.h"
#include "core/util/rng.h"

namespace pac {

PosteriorPanel::PosteriorPanel(const std::string& folder, TaskOptions options, std::int64_t find_hard_begin, std::int64_t find_hard_end,
                               std::string fine_tune_folder, int n_envs, int epochs)
    : folder_(folder), fine_tune_at_start_(std::move(fine_tune_folder)), fine_tune_n_envs_(n_envs), fine_tune_epochs_(epochs),
      options_(std::move(options)), samples_on_(!folder.empty()) {
  if (find_hard_begin < find_hard_end) {
    scan_begin_ = static_cast<int>(find_hard_begin);
    scan_end_ = static_cast<int>(find_hard_end);
    scan_at_start_ = open_hardest_ = true;
  }
}

PosteriorPanel::~PosteriorPanel() {
  for (BackgroundJob* j : {&samples_job_, &train_job_, &scan_job_}) j->Stop();
  takeover_job_.Stop();
}

void PosteriorPanel::StartTraining(const std::string& prior) {
  if (train_job_.running()) return;
  NesConfig config;
  config.n_envs = n_envs_;
  config.epochs = epochs_;
  const std::string out = out_;
  const std::string task = task_;  // the studio's task: the prior's own, or one it can run on (its demonstrations' apart)
  // Its thread's lowered priority passes to its pool's worker, created from there.
  train_job_.Start([this, config, prior, out, task](BackgroundJob::Control& job) {
    try {
      RolloutPool pool(prior, kTrainStream, 1, options_, task);  // one worker: a core stays with the GUI
      NesTrainer t(pool.latent_dim(), config, out, PosteriorMetadata(pool, prior));
      {
        std::lock_guard lock(mu_);
        history_ = t.history();
        epoch_ = t.epoch();
        target_ = t.epochs();
        status_ = t.epoch() > 0 ? "resumed after epoch " + std::to_string(t.epoch()) : "fine-tuning";
      }
      const auto cost = [&](const std::vector<CostQuery>& q, const std::atomic<bool>* cancel) {
        rollouts_total_ = q.size();
        return pool.Costs(q, cancel, [&](std::size_t done, std::size_t total) {
          rollouts_done_ = done;
          job.Progress(static_cast<double>(done), static_cast<double>(total));
        });
      };
      LogInfo("posterior: fine-tuning " + prior + " into " + out + (t.epoch() > 0 ? ", resumed after epoch " + std::to_string(t.epoch()) : ""));
      while (!t.done() && !job.cancelled()) {
        if (!t.RunEpoch(cost, job.cancel_flag())) break;
        LogInfo("posterior: epoch " + std::to_string(t.epoch()) + " of " + std::to_string(t.epochs()) + " saved in " + out);
        std::lock_guard lock(mu_);
        history_ = t.history();
        epoch_ = t.epoch();
      }
      std::lock_guard lock(mu_);
      status_ = t.done() ? "done: " + std::to_string(t.epoch()) + " epochs, best " + std::to_string(t.best_epoch())
                         : "paused after epoch " + std::to_string(t.epoch());
    } catch (const std::exception& e) {
      std::lock_guard lock(mu_);
      status_ = e.what();
      LogError(std::string("posterior: ") + e.what());
    }
  });
}

void PosteriorPanel::StartSamples(const TaskSnapshot& snap) {
  if (samples_job_.running()) return;
  const EnvSpec spec = snap.spec;
  const std::string out = out_;
  const int k = k_;
  samples_job_.Start([this, spec, out, k](BackgroundJob::Control& job) {
    std::vector<SampleDraw> draws;
    std::string status;
    try {
      const TrainedPosterior post = LoadTrainedPosterior(out);
      SampleSet set = RollOutSamples(post, spec, k, 1, options_, job.cancel_flag());
      if (set.k == 0) return;  // the studio is closing
      draws = std::move(set.draws);
      char b[160];
      std::snprintf(b, sizeof b, "environment %lld of seed %llu: prior %d / %d succeed, posterior %d / %d", static_cast<long long>(spec.index),
                    static_cast<unsigned long long>(spec.seed), set.prior_successes, k, set.posterior_successes, k);
      status = b;
      LogInfo("samples view: " + status);
    } catch (const std::exception& e) {
      status = e.what();
      LogError(std::string("samples view: ") + e.what());
    }
    std::lock_guard lock(mu_);
    samples_ = std::move(draws);
    samples_status_ = status;
  });
}

void PosteriorPanel::StartScan() {
  if (scan_job_.running()) return;
  scan_done_ = 0;
  scan_total_ = 0;
  const std::string out = out_, task = task_;
  const int k = k_, begin = scan_begin_, end = scan_end_;
  const bool open_hardest = open_hardest_;
  open_hardest_ = false;
  scan_job_.Start([this, out, task, k, begin, end, open_hardest](BackgroundJob::Control& job) {
    std::vector<EnvComparison> envs;
    std::string status;
    try {
      const TrainedPosterior post = LoadTrainedPosterior(out, task);
      envs = CompareEnvironments(post, kTestStream, begin, end, k, 1, options_, job.cancel_flag(), [&](std::size_t done, std::size_t total) {
        scan_done_ = done;
        scan_total_ = total;
        job.Progress(static_cast<double>(done), static_cast<double>(total));
      });
      if (envs.empty()) {
        status = "cancelled";
      } else {
        int prior = 0, posterior = 0;
        for (const auto& e : envs) {
          prior += e.prior_successes;
          posterior += e.posterior_successes;
        }
        char b[256];
        std::snprintf(b, sizeof b, "test environments %d..%d: prior %d / %d succeed, posterior %d / %d; hardest %lld: prior %d / %d, posterior %d / %d",
                      begin, end - 1, prior, k * (end - begin), posterior, k * (end - begin), static_cast<long long>(envs[0].env),
                      envs[0].prior_successes, k, envs[0].posterior_successes, k);
        status = b;
        LogInfo(std::string("hard environments: ") + b);
      }
    } catch (const std::exception& e) {
      status = e.what();
      LogError(std::string("hard environments: ") + e.what());
    }
    std::lock_guard lock(mu_);
    if (!envs.empty()) {
      hard_ = std::move(envs);
      hard_k_ = k;
      if (open_hardest) env_request_ = hard_.front().env;
    }
    scan_status_ = status;
  });
}

std::optional<std::int64_t> PosteriorPanel::TakeEnvironmentRequest() {
  std::lock_guard lock(mu_);
  std::optional<std::int64_t> r;
  std::swap(r, env_request_);
  return r;
}

// Which test environments the prior fails in most (the same K policies as
// the Samples view), and what the posterior does there; a row opens one.
void PosteriorPanel::DrawFinder() {
  ImGui::TextUnformatted("hard environments (test stream)");
  const bool busy = scan_job_.running();
  if (busy) ImGui::BeginDisabled();
  ImGui::TextUnformatted("from");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("##scan_from", &scan_begin_, 0);
  ImGui::SameLine();
  ImGui::TextUnformatted("to");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("##scan_to", &scan_end_, 0);
  scan_begin_ = std::max(scan_begin_, 0);
  scan_end_ = std::clamp(scan_end_, scan_begin_ + 1, scan_begin_ + 100000);
  if (busy) ImGui::EndDisabled();
  if (scan_at_start_) {
    scan_at_start_ = false;
    StartScan();
  } else if (!busy) {
    if (ImGui::Button("Find hard environments", ImVec2(-1, 0))) StartScan();
  } else if (ImGui::Button("Cancel##scan", ImVec2(-1, 0))) {
    scan_job_.Cancel();
  }
  if (scan_job_.running()) {
    const std::size_t total = scan_total_, done = scan_done_;
    char label[64];
    std::snprintf(label, sizeof label, "%zu / %zu rollouts", done, total);
    ImGui::ProgressBar(total > 0 ? static_cast<float>(done) / static_cast<float>(total) : 0.0f, ImVec2(-1, 0), label);
  }
  std::lock_guard lock(mu_);
  if (!scan_status_.empty()) ImGui::TextWrapped("%s", scan_status_.c_str());
  if (hard_.empty()) return;
  const float rows = static_cast<float>(std::min<std::size_t>(hard_.size(), 8) + 1);
  if (ImGui::BeginTable("hard_envs", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_BordersInnerV,
                        ImVec2(0, rows * ImGui::GetTextLineHeightWithSpacing()))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("env");
    ImGui::TableSetupColumn("prior");
    ImGui::TableSetupColumn("posterior");
    ImGui::TableHeadersRow();
    for (const EnvComparison& e : hard_) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      char id[32];
      std::snprintf(id, sizeof id, "%lld", static_cast<long long>(e.env));
      if (ImGui::Selectable(id, false, ImGuiSelectableFlags_SpanAllColumns)) env_request_ = e.env;
      ImGui::TableNextColumn();
      ImGui::Text("%d / %d", e.prior_successes, hard_k_);
      ImGui::TableNextColumn();
      ImGui::Text("%d / %d", e.posterior_successes, hard_k_);
    }
    ImGui::EndTable();
  }
}

void PosteriorPanel::Update(TaskRunner& runner) {
  if (const auto ready = takeover_job_.TakeReady()) {
    runner.Post(*ready);
    LogInfo("posterior: a sample of " + std::string(out_) + " drives environment " + std::to_string(ready->spec.index) +
            (ready->takeover_after >= 0 ? " until decision " + std::to_string(ready->takeover_after) : std::string()) +
            "; a device's motion or 'Take over now' hands it to you");
  }
}

void PosteriorPanel::StartTakeover(const EnvSpec& spec, int after) {
  const std::string folder = out_;
  takeover_job_.Start([folder, spec] { return PosteriorTakeoverPolicy(folder, spec.seed, spec.index); }, spec, after, options_);
}

// Push and nav: a posterior sample drives the environment on screen until a
// device moves or the button is pressed (grasp is one decision: nothing to take over).
void PosteriorPanel::DrawTakeover(TaskRunner& runner) {
  if (runner.task().one_decision()) return;
  TaskSnapshot snap;
  runner.Sync(snap);
  bool loaded = false;
  {
    std::lock_guard lock(mu_);
    loaded = !history_.empty();
  }
  if (loaded && takeover_at_start_ >= 0 && !snap.busy && snap.pending_intents == 0) {
    StartTakeover(snap.spec, takeover_at_start_);
    takeover_at_start_ = -1;
  }
  if (snap.policy_running) {
    if (ImGui::Button("Take over now##posterior", ImVec2(-1, 0))) runner.Post({TaskIntent::Type::kTakeOver});
  } else {
    const bool can = loaded && !takeover_job_.running() && !snap.busy;
    if (!can) ImGui::BeginDisabled();
    if (ImGui::Button("Run a posterior sample here; take over", ImVec2(-1, 0))) StartTakeover(snap.spec, -1);
    if (!can) ImGui::EndDisabled();
  }
  if (const std::string status = takeover_job_.status(); !status.empty()) ImGui::TextWrapped("%s", status.c_str());
}

void PosteriorPanel::Draw(TaskRunner& runner, const std::string& prior_folder) {
  prior_folder_ = prior_folder;
  const std::string task = runner.task().name();
  if (task != task_) {
    std::snprintf(out_, sizeof out_, "%s", folder_.empty() || !task_.empty() ? ("posterior_" + task).c_str() : folder_.c_str());
    task_ = task;
    scan_job_.Cancel();  // the finder's environments were another task's
    std::lock_guard lock(mu_);
    hard_.clear();
    scan_status_.clear();
    env_request_.reset();
  }
  if (!fine_tune_at_start_.empty()) {
    std::snprintf(out_, sizeof out_, "%s", fine_tune_at_start_.c_str());
    if (fine_tune_n_envs_ > 0) n_envs_ = std::clamp(fine_tune_n_envs_, 1, 100000);
    if (fine_tune_epochs_ > 0) epochs_ = std::clamp(fine_tune_epochs_, 1, 100000);
    fine_tune_at_start_.clear();
    StartTraining(prior_folder);
  }
  const bool busy = train_job_.running();
  if (busy) ImGui::BeginDisabled();
  ImGui::TextWrapped("prior: %s", prior_folder.c_str());
  ImGui::SetNextItemWidth(-60);
  ImGui::InputText("folder##post", out_, sizeof out_);
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("N", &n_envs_, 0);
  n_envs_ = std::clamp(n_envs_, 1, 100000);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("epochs##post", &epochs_, 0);
  epochs_ = std::clamp(epochs_, 1, 100000);
  if (busy) ImGui::EndDisabled();
  if (!busy) {
    if (ImGui::Button("Fine-tune / resume", ImVec2(-1, 0))) StartTraining(prior_folder);
  } else if (ImGui::Button("Pause##post", ImVec2(-1, 0))) {
    train_job_.Cancel();  // the epoch in flight is dropped; resuming starts it again
  }
  // A folder's curves, when no job of this panel writes it.
  if (!busy && history_watch_.Changed(std::filesystem::path(out_) / "posterior.json")) {
    try {
      std::vector<NesEpochStats> saved;
      if (std::filesystem::exists(std::filesystem::path(out_) / "posterior.json")) {
        const nlohmann::json file = NesTrainer::Read(out_);
        saved = NesTrainer::History(file);
        // Resuming this folder needs its N; its epochs are the target so far.
        n_envs_ = file.at("config").at("n_envs").get<int>();
        epochs_ = std::max(epochs_, file.at("config").at("epochs").get<int>());
      }
      std::lock_guard lock(mu_);
      history_ = std::move(saved);
    } catch (const std::exception& e) {
      LogError(e.what());
    }
  }
  std::vector<NesEpochStats> h;
  std::string status;
  int epoch = 0, target = 0;
  {
    std::lock_guard lock(mu_);
    h = history_;
    status = status_;
    epoch = epoch_;
    target = target_;
  }
  if (target > 0) {
    const float in_epoch = rollouts_total_ > 0 && busy ? static_cast<float>(rollouts_done_) / static_cast<float>(rollouts_total_) : 0.0f;
    char label[96];
    std::snprintf(label, sizeof label, "epoch %d of %d%s", epoch, target, busy ? ", rollouts running" : "");
    ImGui::ProgressBar((static_cast<float>(epoch) + in_epoch) / static_cast<float>(target), ImVec2(-1, 0), label);
  }
  if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
  // The guarantee of the folder's certificate, shown only while it certifies
  // the posterior on disk (checked again whenever either file changes).
  const bool cert_changed = certificate_watch_.Changed(std::filesystem::path(out_) / "certificate.json");
  const bool post_changed = guarantee_posterior_watch_.Changed(std::filesystem::path(out_) / "posterior.json");
  if (static_cast<std::uint64_t>(epoch) != guarantee_epoch_ || cert_changed || post_changed) {
    guarantee_epoch_ = static_cast<std::uint64_t>(epoch);
    guarantee_.clear();
    guarantee_problem_.clear();
    guaranteed_success_.reset();
    if (std::filesystem::exists(std::filesystem::path(out_) / "posterior.json")) {
      const CertificateCheck check = CheckCertificate(out_);
      if (check.ok) {
        const Certificate& c = *check.certificate;
        const BoundAttempt& a = c.attempts[static_cast<std::size_t>(c.stated())];
        guarantee_ = c.costs_binary
                         ? Sprintf("guaranteed success %.3f, probability %.3f (epoch %d; %s estimator, %lld samples)", c.guaranteed_success(),
                                   c.probability_both(), c.posterior_epoch, a.estimator.c_str(), a.guarantees.samples)
                         : Sprintf("guaranteed success %.3f, expected cost at most %.3f, both with probability %.3f (epoch %d; %s estimator, %lld samples)",
                                   c.guaranteed_success(), c.cost_bound(), c.probability_both(), c.posterior_epoch, a.estimator.c_str(),
                                   a.guarantees.samples);
        guaranteed_success_ = c.guaranteed_success();
        LogInfo("posterior: certificate verifies: " + guarantee_);
      } else if (check.certificate) {
        guarantee_problem_ = "no guarantee shown: " + check.Summary();
        LogWarning("posterior: " + guarantee_problem_);
      }
    }
  }
  if (!h.empty()) {
    ImGui::Text("training 1 - cost %.3f  1 - Maurer %.3f  KL %.3f nats", 1.0 - h.back().empirical_cost, h.back().bound_estimate(), h.back().kl);
    PlotSpec success = PosteriorSuccessPlot(h, guaranteed_success_), kl = PosteriorKlPlot(h);
    success.title.clear();
    kl.title.clear();
    PlotWidget("##post_success", success, 190.0f);
    PlotWidget("##post_kl", kl, 110.0f);
  }
  if (!guarantee_.empty()) ColouredTextWrapped(ImVec4(0.4f, 0.9f, 0.5f, 1.0f), guarantee_);
  if (!guarantee_problem_.empty()) ColouredTextWrapped(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), guarantee_problem_);
  // Samples view.
  ImGui::Checkbox("samples: prior vs posterior", &samples_on_);
  if (samples_on_) {
    ImGui::SetNextItemWidth(-40);
    ImGui::SliderInt("K", &k_, 1, 50);
    ImGui::Checkbox("prior (thin)", &show_prior_);
    ImGui::SameLine();
    ImGui::Checkbox("posterior (thick)", &show_posterior_);
    {
      std::lock_guard lock(mu_);
      ImGui::TextWrapped("%s%s", samples_status_.c_str(), samples_job_.running() ? " (rolling out...)" : "");
    }
    DrawFinder();
  }
  DrawTakeover(runner);
}

std::vector<SampleDraw> PosteriorPanel::Samples(const TaskSnapshot& snap) {
  if (!samples_on_ || task_.empty()) return {};
  int epoch = 0;
  {
    std::lock_guard lock(mu_);
    epoch = epoch_;
  }
  if (!samples_job_.running() && (samples_scene_ != snap.scene_version || samples_epoch_ != epoch || samples_k_ != k_)) {
    samples_scene_ = snap.scene_version;
    samples_epoch_ = epoch;
    samples_k_ = k_;
    StartSamples(snap);
  }
  std::lock_guard lock(mu_);
  return samples_;
}

}  // namespace pac
