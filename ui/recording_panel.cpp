#include "ui/recording_panel.h"

#include <imgui.h>

#include "ui/widgets.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "core/render/gl_context.h"
#include "core/util/error.h"
#include "core/util/log.h"

namespace pac {
namespace {

void Copy(char* dst, std::size_t n, const std::string& s) {
  std::snprintf(dst, n, "%s", s.c_str());
}

}  // namespace

RecordingPanel::RecordingPanel(const RecordingDefaults& d)
    : begin_(static_cast<int>(d.env_begin)), end_(static_cast<int>(d.env_end)), per_env_(d.per_env),
      keep_failed_(d.keep_failed), start_pending_(d.start) {
  Copy(file_, sizeof file_, d.file);
}

void RecordingPanel::Start(TaskRunner& runner, std::uint64_t seed, const TaskOptions& options) {
  RecordingPlan plan;
  plan.task = runner.task().name();
  plan.options = options;
  plan.seed = seed;
  plan.env_begin = begin_;
  plan.env_end = end_;
  plan.per_env = per_env_;
  plan.keep_failed = keep_failed_;
  plan.file = file_;
  plan.resume = true;  // an existing file of the same task is added to
  try {
    recorder_ = std::make_unique<DemoRecorder>(plan);
  } catch (const std::exception& e) {
    error_ = e.what();
    LogError("recording: " + error_);
    return;
  }
  error_.clear();
  started_ = std::chrono::steady_clock::now();
  const int have = recorder_->kept();
  LogInfo("recording " + plan.task + " into " + plan.file.string() + (have > 0 ? " (resuming: " + std::to_string(have) + " demos there)" : ""));
  posted_env_ = -1;
  ++file_version_;
  TaskSnapshot snap;
  runner.Sync(snap);
  Next(runner, snap);
}

void RecordingPanel::Stop(TaskRunner& runner) {
  save_job_.Stop();  // a save in flight ends first (it is not cancelled: a demo is written whole)
  FinishSave();
  runner.Post({TaskIntent::Type::kStopRecording});
  if (recorder_) {
    LogInfo("recording stopped: " + std::to_string(recorder_->saved_this_session()) + " demos saved to " + std::string(file_));
  }
  recorder_.reset();
}

void RecordingPanel::Toggle(TaskRunner& runner, std::uint64_t seed, const TaskOptions& options) {
  if (active()) {
    Stop(runner);
  } else {
    Start(runner, seed, options);
  }
}

// The next slot: its environment (sampled if it is not the one shown) and a recorded episode.
void RecordingPanel::Next(TaskRunner& runner, const TaskSnapshot& snap) {
  const auto env = recorder_->current_env();
  if (!env) {
    LogInfo("recording: every environment has its " + std::to_string(recorder_->plan().per_env) + " demos (" +
            std::to_string(recorder_->kept()) + " in " + std::string(file_) + ")");
    Stop(runner);
    return;
  }
  if (snap.spec.index != *env || snap.spec.seed != recorder_->plan().seed || posted_env_ != *env) {
    TaskIntent in;
    in.type = TaskIntent::Type::kSample;
    in.seed = recorder_->plan().seed;
    in.index = *env;
    runner.Post(in);
    posted_env_ = *env;
  }
  runner.Post({TaskIntent::Type::kRecord});
}

void RecordingPanel::Update(TaskRunner& runner, const TaskSnapshot& snap, std::uint64_t seed, const TaskOptions& options) {
  if (task_ != runner.task().name()) {
    // Another task: its file and its demos per environment.
    // (The first time, what the command line set stays.)
    const bool first = task_.empty();
    if (recorder_) Stop(runner);
    if (!first || file_[0] == '\0') Copy(file_, sizeof file_, "demos_" + runner.task().name() + ".hdf5");
    if (!first || per_env_ <= 0) per_env_ = runner.task().demos_per_env();
    task_ = runner.task().name();
  }
  if (start_pending_) {
    start_pending_ = false;
    Start(runner, seed, options);
  }
  // A save in flight owns the recorder; the next episode waits for it.
  if (save_job_.running()) return;
  if (FinishSave()) {
    if (!error_.empty()) {
      Stop(runner);
      return;
    }
    Next(runner, snap);
  }
  if (!recorder_) {
    (void)runner.TakeEpisodes(TaskRunner::Which::kOthers);  // no session: hand episodes are not kept
    return;
  }
  if (pending_.empty()) {
    for (HandEpisode& e : runner.TakeEpisodes(TaskRunner::Which::kOthers)) pending_.push_back(std::move(e));
  }
  if (pending_.empty()) return;
  // The re-simulation with observations and the write, off the GUI thread
  // (its own GL context); the recorder is the job's until it ends.
  HandEpisode e = std::move(pending_.front());
  pending_.pop_front();
  save_job_.Start([this, e = std::move(e)](BackgroundJob::Control& job) {
    job.Progress(0, 1, "saving the demo of environment " + std::to_string(e.spec.index));
    SaveResult r;
    r.episode = "environment " + std::to_string(e.spec.index) + ": " + (e.success ? "success" : "failure") + ", " +
                std::to_string(e.actions.size()) + " actions, ";
    r.success = e.success;
    try {
      EglContext context;
      Renderer renderer;
      // The job's own task (the studio may change its runner meanwhile), built as the recording's plan says.
      const auto task = MakeTask(recorder_->plan().task, recorder_->plan().options);
      r.saved = recorder_->Save(*task, e, renderer);
    } catch (const std::exception& ex) {
      r.error = ex.what();
    }
    job.Progress(1, 1);
    std::lock_guard lock(save_mu_);
    save_result_ = std::move(r);
  });
}

// The GUI thread takes the ended save's result (true if there was one).
bool RecordingPanel::FinishSave() {
  std::optional<SaveResult> r;
  {
    std::lock_guard lock(save_mu_);
    r.swap(save_result_);
  }
  if (!r) return false;
  if (!r->error.empty()) {
    error_ = r->error;
    LogError("recording: " + error_);
    return true;
  }
  ++file_version_;
  last_success_ = r->success;
  last_ = r->episode + (r->saved ? "saved" : "not kept");
  LogInfo("recording: " + last_);
  return true;
}

void RecordingPanel::Draw(TaskRunner& runner, const TaskSnapshot& snap, std::uint64_t seed, const TaskOptions& options) {
  const bool on = active();
  if (on) ImGui::BeginDisabled();
  ImGui::SetNextItemWidth(-1);
  ImGui::InputText("##file", file_, sizeof file_);
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("##begin", &begin_, 0);
  ImGui::SameLine();
  ImGui::TextUnformatted("to");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("environments", &end_, 0);
  begin_ = std::max(begin_, 0);
  end_ = std::max(end_, begin_ + 1);
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("demos / env", &per_env_);
  per_env_ = std::clamp(per_env_, 1, 100);
  ImGui::Checkbox("keep failed demos", &keep_failed_);
  if (on) ImGui::EndDisabled();

  if (!on) {
    if (ImGui::Button("Start recording (Enter)", ImVec2(-1, 0))) Start(runner, seed, options);
  } else {
    if (ImGui::Button(snap.sim.playing ? "Pause" : "Resume", ImVec2(80, 0))) {
      runner.Post({snap.sim.playing ? TaskIntent::Type::kPause : TaskIntent::Type::kPlay});
    }
    ImGui::SameLine();
    if (ImGui::Button("Stop", ImVec2(-1, 0))) Stop(runner);
  }
  const bool saving = save_job_.running();
  if (saving) {
    // The recorder is the save's until it ends: its controls wait.
    const BackgroundJob::State js = save_job_.state();
    ImGui::ProgressBar(static_cast<float>(js.fraction()), ImVec2(-1, 0), js.status.c_str());
  }
  if (on && !saving) {
    const bool any = recorder_->saved_this_session() > 0;
    if (!any) ImGui::BeginDisabled();
    if (ImGui::Button("Discard last", ImVec2(110, 0)) && recorder_->DiscardLast()) {
      // The episode in flight goes on; the discarded slot is recorded again in its turn.
      ++file_version_;
      LogInfo("recording: the last demo was discarded");
    }
    ImGui::SameLine();
    if (ImGui::Button("Re-record", ImVec2(-1, 0)) && recorder_->DiscardLast()) {
      ++file_version_;
      LogInfo("recording: the last demo was discarded; recording it again");
      posted_env_ = -1;
      Next(runner, snap);
    }
    if (!any) ImGui::EndDisabled();
    if (ImGui::Button("Next environment", ImVec2(-1, 0))) {
      recorder_->SkipEnvironment();
      Next(runner, snap);
    }
  }
  if (on && recorder_ && !saving) {
    const int kept = recorder_->kept(), target = recorder_->target();
    const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count() / 60.0;
    const auto env = recorder_->current_env();
    char label[64];
    std::snprintf(label, sizeof label, "%d of %d demos", kept, target);
    ImGui::ProgressBar(target > 0 ? static_cast<float>(kept) / static_cast<float>(target) : 0.0f, ImVec2(-1, 0), label);
    if (env) {
      ImGui::Text("environment %lld: demo %d of %d", static_cast<long long>(*env), recorder_->kept_in(*env) + 1,
                  recorder_->plan().per_env);
    }
    ImGui::Text("%.0f:%02.0f elapsed, %.1f demos/min", std::floor(minutes), std::fmod(minutes * 60.0, 60.0),
                minutes > 0 ? recorder_->saved_this_session() / minutes : 0.0);
    if (snap.recording) {
      ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "REC  %d actions", snap.recorded_actions);
    } else if (snap.busy) {
      ImGui::TextDisabled("executing...");
    }
  }
  if (!last_.empty()) {
    ImGui::TextColored(last_success_ ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "last: %s", last_.c_str());
  }
  if (!error_.empty()) ColouredTextWrapped(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), error_);
}

}  // namespace pac
