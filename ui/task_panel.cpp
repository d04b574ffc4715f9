#include "ui/task_panel.h"

#include <imgui.h>

#include <algorithm>
#include <utility>

namespace pac {

TaskPanel::TaskPanel(std::string first_task, TaskOptions options, std::uint64_t seed, std::int64_t env)
    : first_task_(std::move(first_task)), options_(std::move(options)), seed_(static_cast<int>(seed)), env_(static_cast<int>(env)) {}

void TaskPanel::Open(TaskRunner& runner) {
  TaskIntent in;
  in.type = TaskIntent::Type::kSample;
  in.seed = static_cast<std::uint64_t>(seed_);
  in.index = env_;
  runner.Post(in);
}

void TaskPanel::OpenTest(TaskRunner& runner, std::int64_t index) {
  seed_ = static_cast<int>(kTestStream);
  env_ = static_cast<int>(index);
  Open(runner);
}

void TaskPanel::RunExpert(TaskRunner& runner, int demo) {
  demo_ = demo;
  TaskIntent in;
  in.type = TaskIntent::Type::kRunExpert;
  in.demo = demo;
  runner.Post(in);
}

std::unique_ptr<TaskRunner> TaskPanel::Draw(TaskRunner& runner, const TaskSnapshot& snap, ViewMode& mode) {
  std::unique_ptr<TaskRunner> swapped;
  const std::string current = runner.task().name();
  ImGui::SetNextItemWidth(-1);
  if (ImGui::BeginCombo("##task", ("task: " + current).c_str())) {
    for (const auto& name : tasks_) {
      if (ImGui::Selectable(name.c_str(), name == current) && name != current) {
        swapped = std::make_unique<TaskRunner>(MakeTask(name, OptionsFor(name)), static_cast<std::uint64_t>(seed_), env_);
      }
    }
    ImGui::EndCombo();
  }
  ImGui::SetNextItemWidth(110);
  ImGui::InputInt("seed", &seed_);
  ImGui::SetNextItemWidth(110);
  ImGui::InputInt("environment", &env_);
  seed_ = std::max(seed_, 0);
  env_ = std::max(env_, 0);
  // An expert, a replay or a grasp holds the controls; a driven decision (0.2 s) does not.
  const bool busy = snap.busy && (snap.demo >= 0 || snap.replay_step >= 0 || snap.jog);
  if (busy) ImGui::BeginDisabled();
  if (ImGui::Button("Sample", ImVec2(70, 0))) Open(runner);
  ImGui::SameLine();
  if (ImGui::Button("Next", ImVec2(60, 0))) {
    ++env_;
    Open(runner);
  }
  ImGui::SetNextItemWidth(110);
  ImGui::SliderInt("demo", &demo_, 0, std::max(0, snap.demos_per_env - 1));
  if (ImGui::Button("Run expert", ImVec2(-1, 0))) RunExpert(runner, demo_);
  if (ImGui::Button("Reset episode", ImVec2(-1, 0))) runner.Post({TaskIntent::Type::kResetEpisode});
  if (busy) ImGui::EndDisabled();
  if (snap.has_map) {
    ImGui::TextUnformatted("view");
    ImGui::SameLine();
    int m = static_cast<int>(mode);
    ImGui::RadioButton("free", &m, 0);
    ImGui::SameLine();
    ImGui::RadioButton("follow", &m, 1);
    ImGui::SameLine();
    ImGui::RadioButton("top", &m, 2);
    mode = static_cast<ViewMode>(m);
    ImGui::Text("step %lld of the episode", static_cast<long long>(snap.episode_steps));
    ImGui::TextDisabled("arrows drive, Backspace resets");
  }
  if (snap.policy_running) {
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "the %s drives: decision %d", snap.policy_kind.c_str(), snap.replay_step);
  } else if (snap.replay_step >= 0) {
    ImGui::TextColored(ImVec4(0.5f, 0.8f, 1.0f, 1.0f), "replaying: action %d", snap.replay_step);
  } else if (busy && snap.demo >= 0) {
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "expert running (demo %d)...", snap.demo);
  } else if (busy && snap.jog) {
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "executing the grasp...");
  } else if (snap.done) {
    ImGui::TextColored(snap.success ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s: %s, cost %.3f", snap.ended_by.c_str(),
                       snap.success ? "success" : "failure", snap.cost);
  } else {
    ImGui::TextDisabled("environment %lld ready", static_cast<long long>(snap.spec.index));
  }
  ImGui::Separator();
  return swapped;
}

}  // namespace pac
