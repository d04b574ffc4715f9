#include "ui/simulation_panel.h"

#include <imgui.h>

#include <string>

namespace pac {

void PostPlay(SimRunner* sim, TaskRunner* task, bool play) {
  if (sim != nullptr) sim->Post({play ? SimIntent::Type::kPlay : SimIntent::Type::kPause, 0.0});
  if (task != nullptr) task->Post({play ? TaskIntent::Type::kPlay : TaskIntent::Type::kPause});
}

void SimulationPanel::Draw(const SceneDesc& scene, const SimSnapshot& snap, SimRunner* sim, TaskRunner* task) {
  if (ImGui::Button(snap.playing ? "Pause" : "Play", ImVec2(70, 0))) PostPlay(sim, task, !snap.playing);
  if (sim != nullptr) {
    ImGui::SameLine();
    if (ImGui::Button("Step", ImVec2(60, 0))) sim->Post({SimIntent::Type::kStep, 1.0});
    ImGui::SameLine();
    if (ImGui::Button("Reset", ImVec2(60, 0))) sim->Post({SimIntent::Type::kReset, 0.0});
  }
  ImGui::Spacing();
  ImGui::TextUnformatted("Real-time factor");
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderFloat("##rtf", &rtf_, 0.05f, 10.0f, "x %.2f", ImGuiSliderFlags_Logarithmic)) {
    if (sim != nullptr) sim->Post({SimIntent::Type::kSetRealTimeFactor, rtf_});
    if (task != nullptr) {
      TaskIntent in;
      in.type = TaskIntent::Type::kSetRealTimeFactor;
      in.value = rtf_;
      task->Post(in);
    }
  }
  ImGui::Spacing();
  if (ImGui::BeginTable("simstats", 2, ImGuiTableFlags_SizingStretchProp)) {
    auto row = [](const char* k, const char* fmt, double v) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(k);
      ImGui::TableNextColumn();
      ImGui::Text(fmt, v);
    };
    row("sim time", "%.3f s", snap.time_s);
    row("steps", "%.0f", static_cast<double>(snap.steps));
    row("step", "%.2f ms", 1000.0 * scene.world.time_step_s);
    row("physics", "%.0f Hz", snap.physics_rate_hz);
    row("real time", "x %.2f", snap.real_time_factor);
    row("contacts", "%.0f", static_cast<double>(snap.contacts));
    row("solver iters", "%.0f", static_cast<double>(scene.world.solver_iterations));
    ImGui::EndTable();
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Bodies");
  if (ImGui::BeginTable("bodies", 2, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
    for (std::size_t i = 0; i < scene.bodies.size() && i < snap.poses.size(); ++i) {
      if (scene.bodies[i].mass_kg == 0.0) continue;  // static bodies do not move
      const Eigen::Vector3d p = snap.poses[i].translation();
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(scene.bodies[i].name.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.3f %.3f %.3f", p.x(), p.y(), p.z());
    }
    ImGui::EndTable();
  }
  for (std::size_t r = 0; r < scene.robots.size() && r < snap.joint_positions.size(); ++r) {
    const RobotModel& m = *scene.robots[r].model;
    const auto actuated = m.ActuatedJoints();
    ImGui::Separator();
    ImGui::Text("Robot %s", scene.robots[r].name.c_str());
    if (ImGui::BeginTable(("joints" + std::to_string(r)).c_str(), 2, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
      for (std::size_t c = 0; c < actuated.size(); ++c) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(m.joints[static_cast<std::size_t>(actuated[c])].name.c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%.3f", snap.joint_positions[r][static_cast<Eigen::Index>(c)]);
      }
      ImGui::EndTable();
    }
  }
  ImGui::Spacing();
  ImGui::TextDisabled("Space play/pause  . step");
  ImGui::TextDisabled("Backspace reset  Home view");
}

}  // namespace pac
