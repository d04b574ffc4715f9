#pragma once
// A gamepad (through GLFW's joystick API, in the studio) as a twist: sticks
// and triggers in GLFW's standard gamepad layout.
#include <array>

#include "devices/command.h"

namespace pac {

struct GamepadConfig {
  double dead_zone = 0.15;          // of a stick's travel
  double linear_speed_mps = 0.12;   // at full travel
  double angular_speed_radps = 0.8;
};

// GLFW's layout: axes left x, left y (down +), right x, right y (down +),
// left trigger, right trigger (-1 released .. 1 pressed); buttons A, B, X, Y,
// left bumper, right bumper, back, start, guide, left thumb, right thumb, up,
// right, down, left.
struct GamepadState {
  std::array<float, 6> axes{0, 0, 0, 0, -1, -1};
  std::array<unsigned char, 15> buttons{};
};

// Left stick: forward/back and left/right; triggers: up (right) and down
// (left); right stick: yaw (x) and pitch (y); bumpers: roll. A: gripper, B:
// record, as edges against `previous`.
TeleopCommand GamepadCommand(const GamepadState& now, const GamepadState& previous, const GamepadConfig& config);

}  // namespace pac
