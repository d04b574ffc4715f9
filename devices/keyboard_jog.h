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

namespace pac {

// The keys of a jog by name: w s a d r f u o i k j l (as KeyboardJogHelp
// lists them), "shift"; taps: "g" (gripper), "enter" (record), "up" "down"
// "left" "right" (the navigation primitives).
struct KeyTaps {
  bool gripper = false, record = false;
  std::vector<int> primitives;  // 0 forward, 1 backward, 2 left, 3 right, in order
};

// A scripted keyboard for headless teleoperation and tests: lines
// "START END KEY..." (seconds from the start; '#' starts a comment). Held keys
// are down for START <= t < END; taps fire once, at START.
class KeyScript {
 public:
  // Throws InputError naming the file, the line and what is wrong.
  static KeyScript Load(const std::string& file);
  static KeyScript Parse(const std::string& text, const std::string& name);
  JogKeyState HeldAt(double t) const;
  // Taps with START in [from, to).
  KeyTaps TapsIn(double from, double to) const;

 private:
  struct Line {
    double start = 0, end = 0;
    std::vector<std::string> keys;
  };
  std::vector<Line> lines_;
};

}  // namespace pac
