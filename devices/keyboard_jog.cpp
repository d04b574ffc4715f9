#include "devices/keyboard_jog.h"

namespace pac {

TeleopCommand KeyboardJogCommand(const JogKeyState& keys, const KeyboardJogConfig& config) {
  auto axis = [&](JogKey plus, JogKey minus) {
    return (keys.held[static_cast<std::size_t>(plus)] ? 1.0 : 0.0) -
           (keys.held[static_cast<std::size_t>(minus)] ? 1.0 : 0.0);
  };
  const double scale = keys.fast ? config.fast_factor : 1.0;
  TeleopCommand c;
  c.linear = scale * config.linear_speed_mps *
             Eigen::Vector3d(axis(JogKey::kXPlus, JogKey::kXMinus), axis(JogKey::kYPlus, JogKey::kYMinus),
                             axis(JogKey::kZPlus, JogKey::kZMinus));
  c.angular = scale * config.angular_speed_radps *
              Eigen::Vector3d(axis(JogKey::kRollPlus, JogKey::kRollMinus), axis(JogKey::kPitchPlus, JogKey::kPitchMinus),
                              axis(JogKey::kYawPlus, JogKey::kYawMinus));
  return c;
}

std::vector<std::string> KeyboardJogHelp() {
  return {"W / S      +x / -x",  "A / D      +y / -y",    "R / F      +z / -z",
          "U / O      roll +/-", "I / K      pitch +/-", "J / L      yaw +/-",
          "Shift      fast"};
}

}  // namespace pac
