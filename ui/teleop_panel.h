#pragma once
// The Teleoperation section (GUI thread, task mode): the devices' state
// (SpaceMouse, gamepad), the command frame (world or viewer) of an arm task,
// the twist sent and the end effector's position, the grasp button; and,
// each frame, the devices' summed command to the task runner, the nav
// task's arrow keys and scripted taps as primitives, the grasp and record
// buttons as actions. The keys' overlay is drawn over the viewport.
#include <imgui.h>

#include <memory>
#include <string>
#include <vector>

#include "core/tasks/task_runner.h"
#include "devices/spacemouse.h"
#include "ui/teleop_input.h"

namespace pac {

// Posts one of nav's primitives (0 forward, 1 backward, 2 left, 3 right).
void PostPrimitive(TaskRunner& runner, int primitive);

class TeleopPanel {
 public:
  // window: a GLFW window exists (gamepads can be read); key_script: teleop --keys' file, or empty.
  TeleopPanel(const SpaceMouseConfig& spacemouse, bool window, const std::string& key_script);

  // The section's widgets.
  void Draw(TaskRunner& runner, const TaskSnapshot& snap, bool& show_keys);
  // Once per frame: reads the devices (the jog keys only when `keyboard`:
  // no text field has them), turns an arm's command by `view_heading` (rad)
  // when the viewer's frame is chosen, adds the gizmo's twist and sends it.
  // Returns true when a device's record button was pressed.
  bool Poll(TaskRunner& runner, const TaskSnapshot& snap, const std::vector<int>& pressed, bool keyboard, double t_s,
            double view_heading, const Eigen::Vector3d& gizmo_twist);
  // A device that is read each frame rather than by window events (a
  // SpaceMouse, a gamepad, the key script) is there, or the last command
  // moved the robot: the frames must come at the device's rate.
  bool live() const;

 private:
  TeleopInput input_;
  TeleopCommand last_command_;
  bool frame_viewport_ = false;
};

// The studio's and teleoperation's keys, in a window at `pos` (over the viewport).
void DrawKeysOverlay(ImVec2 pos, bool* open);

}  // namespace pac
