#pragma once
// The studio's teleoperation input (GUI thread): the SpaceMouse, the
// keyboard's 6-dof jog, the first gamepad GLFW finds and, for tests and
// demos, a key script; their commands summed into one, in the command frame
// (forward, left, up) of the world or of the viewer.
#include <memory>
#include <string>

#include "devices/gamepad.h"
#include "devices/keyboard_jog.h"
#include "devices/spacemouse.h"

namespace pac {

class TeleopInput {
 public:
  // gamepads: GLFW is initialised (a window), so its joysticks can be read.
  TeleopInput(const SpaceMouseConfig& spacemouse, bool gamepads, const std::string& key_script);

  // Once per frame; `keyboard`: the jog keys are the robot's (no text field
  // has them); `pressed`: the frame's key presses in order (GLFW key codes),
  // so that a tap shorter than a frame still counts.
  TeleopCommand Poll(bool keyboard, const std::vector<int>& pressed, double t_s);
  const SpaceMouse& spacemouse() const { return mouse_; }
  const std::string& gamepad_name() const { return gamepad_name_; }
  bool scripted() const { return has_script_; }
  // Primitive taps (0 forward, 1 backward, 2 left, 3 right) from the script this frame.
  const std::vector<int>& scripted_primitives() const { return primitives_; }

  KeyboardJogConfig keyboard_config;
  GamepadConfig gamepad_config;

 private:
  SpaceMouse mouse_;
  bool gamepads_;
  GamepadState previous_pad_;
  std::string gamepad_name_;
  KeyScript script_;
  bool has_script_ = false;
  double script_t_ = 0.0;
  std::vector<int> primitives_;
};

}  // namespace pac
