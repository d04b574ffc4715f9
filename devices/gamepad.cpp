#include "devices/gamepad.h"

#include <algorithm>
#include <cmath>

namespace pac {

TeleopCommand GamepadCommand(const GamepadState& s, const GamepadState& previous, const GamepadConfig& c) {
  const auto stick = [&](float v) {
    const double a = std::abs(static_cast<double>(v));
    return a <= c.dead_zone ? 0.0 : std::copysign((std::min(a, 1.0) - c.dead_zone) / (1.0 - c.dead_zone), static_cast<double>(v));
  };
  const auto trigger = [](float v) { return std::clamp(0.5 * (static_cast<double>(v) + 1.0), 0.0, 1.0); };
  TeleopCommand cmd;
  cmd.linear = c.linear_speed_mps * Eigen::Vector3d(-stick(s.axes[1]), -stick(s.axes[0]), trigger(s.axes[5]) - trigger(s.axes[4]));
  const double roll = (s.buttons[5] != 0 ? 1.0 : 0.0) - (s.buttons[4] != 0 ? 1.0 : 0.0);
  cmd.angular = c.angular_speed_radps * Eigen::Vector3d(roll, -stick(s.axes[3]), -stick(s.axes[2]));
  cmd.toggle_gripper = s.buttons[0] != 0 && previous.buttons[0] == 0;
  cmd.toggle_record = s.buttons[1] != 0 && previous.buttons[1] == 0;
  return cmd;
}

}  // namespace pac
