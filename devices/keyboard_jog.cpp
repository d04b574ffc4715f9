#include "devices/keyboard_jog.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include "core/util/error.h"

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

namespace pac {
namespace {

// The jog key of a name, or -1.
int JogKeyOf(const std::string& k) {
  static const char* names[] = {"w", "s", "a", "d", "r", "f", "u", "o", "i", "k", "j", "l"};
  for (int i = 0; i < 12; ++i) {
    if (k == names[i]) return i;
  }
  return -1;
}

int PrimitiveOf(const std::string& k) {
  return k == "up" ? 0 : k == "down" ? 1 : k == "left" ? 2 : k == "right" ? 3 : -1;
}

}  // namespace

KeyScript KeyScript::Load(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError("key script " + file + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), file);
}

KeyScript KeyScript::Parse(const std::string& text, const std::string& name) {
  KeyScript s;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    Line l;
    std::string start, end;
    if (!(words >> start)) continue;  // blank
    const auto where = [&] { return "key script " + name + ", line " + std::to_string(number) + ": "; };
    try {
      l.start = std::stod(start);
      if (!(words >> end)) throw std::invalid_argument("end");
      l.end = std::stod(end);
    } catch (const std::exception&) {
      throw InputError(where() + "expected 'START END KEY...' (seconds, then key names)");
    }
    if (!(l.start >= 0.0 && l.end >= l.start)) throw InputError(where() + "needs 0 <= START <= END");
    for (std::string k; words >> k;) {
      for (auto& c : k) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (JogKeyOf(k) < 0 && PrimitiveOf(k) < 0 && k != "shift" && k != "g" && k != "enter") {
        throw InputError(where() + "unknown key '" + k + "' (w s a d r f u o i k j l shift g enter up down left right)");
      }
      l.keys.push_back(k);
    }
    if (l.keys.empty()) throw InputError(where() + "no keys");
    s.lines_.push_back(std::move(l));
  }
  return s;
}

JogKeyState KeyScript::HeldAt(double t) const {
  JogKeyState k;
  for (const auto& l : lines_) {
    if (!(t >= l.start && t < l.end)) continue;
    for (const auto& name : l.keys) {
      if (const int j = JogKeyOf(name); j >= 0) k.held[static_cast<std::size_t>(j)] = true;
      if (name == "shift") k.fast = true;
    }
  }
  return k;
}

KeyTaps KeyScript::TapsIn(double from, double to) const {
  KeyTaps taps;
  for (const auto& l : lines_) {
    if (!(l.start >= from && l.start < to)) continue;
    for (const auto& name : l.keys) {
      taps.gripper = taps.gripper || name == "g";
      taps.record = taps.record || name == "enter";
      if (const int p = PrimitiveOf(name); p >= 0) taps.primitives.push_back(p);
    }
  }
  return taps;
}

}  // namespace pac
