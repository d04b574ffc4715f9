#include "ui/teleop_input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>

namespace pac {

TeleopInput::TeleopInput(const SpaceMouseConfig& spacemouse, bool gamepads, const std::string& key_script)
    : mouse_(spacemouse), gamepads_(gamepads) {
  if (!key_script.empty()) {
    script_ = KeyScript::Load(key_script);
    has_script_ = true;
  }
}

TeleopCommand TeleopInput::Poll(bool keyboard, const std::vector<int>& pressed, double t_s) {
  TeleopCommand cmd = mouse_.Poll();
  const auto add = [&](const TeleopCommand& c) {
    cmd.linear += c.linear;
    cmd.angular += c.angular;
    cmd.toggle_gripper = cmd.toggle_gripper || c.toggle_gripper;
    cmd.toggle_record = cmd.toggle_record || c.toggle_record;
  };
  if (keyboard) {
    // W S A D R F U O I K J L in JogKey order; Shift is fast; G the gripper, Enter recording.
    static const int keys[] = {GLFW_KEY_W, GLFW_KEY_S, GLFW_KEY_A, GLFW_KEY_D, GLFW_KEY_R, GLFW_KEY_F,
                               GLFW_KEY_U, GLFW_KEY_O, GLFW_KEY_I, GLFW_KEY_K, GLFW_KEY_J, GLFW_KEY_L};
    JogKeyState held;
    for (std::size_t k = 0; k < held.held.size(); ++k) held.held[k] = ImGui::IsKeyDown(keys[k]);
    held.fast = ImGui::GetIO().KeyShift;
    TeleopCommand c = KeyboardJogCommand(held, keyboard_config);
    const auto tapped = [&](int key) { return std::find(pressed.begin(), pressed.end(), key) != pressed.end(); };
    c.toggle_gripper = tapped(GLFW_KEY_G);
    c.toggle_record = tapped(GLFW_KEY_ENTER) || tapped(GLFW_KEY_KP_ENTER);
    add(c);
  }
  primitives_.clear();
  if (has_script_) {
    TeleopCommand c = KeyboardJogCommand(script_.HeldAt(t_s), keyboard_config);
    const KeyTaps taps = script_.TapsIn(script_t_, t_s);
    script_t_ = t_s;
    c.toggle_gripper = taps.gripper;
    c.toggle_record = taps.record;
    primitives_ = taps.primitives;
    add(c);
  }
  gamepad_name_.clear();
  if (gamepads_) {
    for (int j = GLFW_JOYSTICK_1; j <= GLFW_JOYSTICK_LAST; ++j) {
      GLFWgamepadstate state;
      if (!glfwJoystickIsGamepad(j) || !glfwGetGamepadState(j, &state)) continue;
      GamepadState now;
      for (std::size_t a = 0; a < now.axes.size(); ++a) now.axes[a] = state.axes[a];
      for (std::size_t b = 0; b < now.buttons.size(); ++b) now.buttons[b] = state.buttons[b];
      add(GamepadCommand(now, previous_pad_, gamepad_config));
      previous_pad_ = now;
      const char* name = glfwGetGamepadName(j);
      gamepad_name_ = name != nullptr ? name : "gamepad";
      break;
    }
  }
  return cmd;
}

}  // namespace pac
