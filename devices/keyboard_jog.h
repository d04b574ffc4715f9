#pragma once
// The keyboard's 6-dof jog: which keys move which axis, and the resulting twist.
#include <array>
#include <string>
#include <vector>

#include "devices/command.h"

namespace pac {

// Jog axes in command order: +x -x +y -y +z -z, then roll, pitch, yaw (+/-).
enum class JogKey { kXPlus, kXMinus, kYPlus, kYMinus, kZPlus, kZMinus,
                    kRollPlus, kRollMinus, kPitchPlus, kPitchMinus, kYawPlus, kYawMinus, kCount };

struct KeyboardJogConfig {
  double linear_speed_mps = 0.10;   // at normal speed
  double angular_speed_radps = 0.6;
  double fast_factor = 3.0;         // with the speed modifier (Shift) held
};

// Which keys are held this tick.
struct JogKeyState {
  std::array<bool, static_cast<std::size_t>(JogKey::kCount)> held{};
  bool fast = false;
};

TeleopCommand KeyboardJogCommand(const JogKeyState& keys, const KeyboardJogConfig& config);

// Lines for the help overlay: "W / S   +x / -x" and so on.
std::vector<std::string> KeyboardJogHelp();

}  // namespace pac
