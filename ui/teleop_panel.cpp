#include "ui/teleop_panel.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "devices/keyboard_jog.h"

namespace pac {

void PostPrimitive(TaskRunner& runner, int primitive) {
  TaskIntent in;
  in.type = TaskIntent::Type::kAct;
  in.action = Eigen::VectorXd::Zero(4);
  in.action[primitive] = 1.0;
  runner.Post(in);
}

TeleopPanel::TeleopPanel(const SpaceMouseConfig& spacemouse, bool window, const std::string& key_script)
    : input_(spacemouse, window, key_script) {}

void TeleopPanel::Draw(TaskRunner& runner, const TaskSnapshot& snap, bool& show_keys) {
  const SpaceMouse& mouse = input_.spacemouse();
  ImGui::TextColored(mouse.connected() ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(0.7f, 0.7f, 0.7f, 1.0f), "SpaceMouse: %s",
                     mouse.connected() ? "connected" : "not connected");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", mouse.status().c_str());
  ImGui::TextWrapped("%s", mouse.status().c_str());
  ImGui::Text("gamepad: %s", input_.gamepad_name().empty() ? "none" : input_.gamepad_name().c_str());
  if (!snap.has_map) {
    ImGui::TextUnformatted("frame");
    ImGui::SameLine();
    int f = frame_viewport_ ? 1 : 0;
    ImGui::RadioButton("world", &f, 0);
    ImGui::SameLine();
    ImGui::RadioButton("viewport", &f, 1);
    frame_viewport_ = f == 1;
  }
  const Eigen::Vector3d& v = last_command_.linear;
  ImGui::Text("twist %+.2f %+.2f %+.2f m/s, yaw %+.2f", v.x(), v.y(), v.z(), last_command_.angular.z());
  const Eigen::Vector3d p = snap.end_effector.translation();
  ImGui::Text("%s %.3f %.3f %.3f", snap.has_map ? "base" : "gripper", p.x(), p.y(), p.z());
  if (snap.jog) {
    if (ImGui::Button("Execute grasp (G, button 1)", ImVec2(-1, 0))) runner.Post({TaskIntent::Type::kExecute});
  }
  if (ImGui::Button(show_keys ? "Hide keys (H)" : "Keys (H)", ImVec2(-1, 0))) show_keys = !show_keys;
}

bool TeleopPanel::Poll(TaskRunner& runner, const TaskSnapshot& snap, const std::vector<int>& pressed, bool keyboard, double t_s,
                       double view_heading, const Eigen::Vector3d& gizmo_twist) {
  // Arrow keys drive nav's primitives: forward, backward, turn left, right.
  // Every press and repeat counts, even a tap shorter than a frame.
  if (snap.has_map) {
    for (const int key : pressed) {
      const int primitive = key == GLFW_KEY_UP ? 0 : key == GLFW_KEY_DOWN ? 1 : key == GLFW_KEY_LEFT ? 2 : key == GLFW_KEY_RIGHT ? 3 : -1;
      if (primitive >= 0) PostPrimitive(runner, primitive);
    }
  }
  TeleopCommand cmd = input_.Poll(keyboard, pressed, t_s);
  // Driving is robot-centric; the arm's command is in the world's or the viewer's frame.
  if (!snap.has_map && frame_viewport_) cmd = RotateAboutVertical(cmd, view_heading);
  cmd.linear += gizmo_twist;
  last_command_ = cmd;
  runner.SetTwist({cmd.linear, cmd.angular});
  for (const int p : input_.scripted_primitives()) PostPrimitive(runner, p);
  if (cmd.toggle_gripper) runner.Post({TaskIntent::Type::kExecute});
  return cmd.toggle_record;
}

bool TeleopPanel::live() const {
  const bool moving = !last_command_.linear.isZero(0.0) || !last_command_.angular.isZero(0.0);
  return moving || input_.scripted() || input_.spacemouse().connected() || !input_.gamepad_name().empty();
}

void DrawKeysOverlay(ImVec2 pos, bool* open) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("Keys", open, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoMove);
  ImGui::TextUnformatted("Teleoperation (gripper jog, push, drive)");
  for (const auto& line : KeyboardJogHelp()) ImGui::TextUnformatted(line.c_str());
  ImGui::TextUnformatted("G          execute the grasp");
  ImGui::TextUnformatted("Enter      start / stop recording");
  ImGui::TextUnformatted("arrows     nav primitives");
  ImGui::Separator();
  ImGui::TextUnformatted("Space      play / pause");
  ImGui::TextUnformatted("Backspace  reset the episode");
  ImGui::TextUnformatted("Home       reset the view");
  ImGui::TextUnformatted("H          this help   Ctrl+Q quit");
  ImGui::Separator();
  ImGui::TextUnformatted("SpaceMouse: push/pull, twist; button 1 grasp, 2 record");
  ImGui::TextUnformatted("Gamepad: sticks, triggers up/down; A grasp, B record");
  ImGui::End();
}

}  // namespace pac
