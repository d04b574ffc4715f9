#include "devices/spacemouse.h"

#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "core/util/log.h"

namespace pac {
namespace {

// libspnav keeps one connection per process.
std::atomic<int> g_instances{0};

std::string SocketPath() {
  if (const char* p = std::getenv("SPNAV_SOCKET"); p != nullptr && *p != '\0') return p;
  return "/var/run/spnav.sock";
}

bool IsSocket(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
}

}  // namespace

SpaceMouseConfig SpaceMouseConfig::Load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("SpaceMouse config " + file.string() + ": cannot be read");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError("SpaceMouse config " + file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError("SpaceMouse config " + file.string() + ": expected a JSON object");
  SpaceMouseConfig c;
  const auto bad = [&](const std::string& key, const std::string& why) {
    return InputError("SpaceMouse config " + file.string() + ": '" + key + "' " + why);
  };
  const auto number = [&](const char* key, double& out, double lo, double hi) {
    if (!j.contains(key)) return;
    if (!j[key].is_number()) throw bad(key, "must be a number");
    out = j[key].get<double>();
    if (!(out >= lo && out <= hi)) throw bad(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  number("full_scale", c.full_scale, 1.0, 1e5);
  number("dead_zone", c.dead_zone, 0.0, 0.95);
  number("timeout_s", c.timeout_s, 0.01, 5.0);
  number("linear_speed_mps", c.linear_speed_mps, 0.0, 2.0);
  number("angular_speed_radps", c.angular_speed_radps, 0.0, 10.0);
  const auto six = [&](const char* key, auto& out, auto check) {
    if (!j.contains(key)) return;
    if (!j[key].is_array() || j[key].size() != 6) throw bad(key, "must be a list of 6 values (forward, left, up, roll, pitch, yaw)");
    for (std::size_t k = 0; k < 6; ++k) check(j[key][k], out[k]);
  };
  six("axis_map", c.axis_map, [&](const nlohmann::json& v, int& out) {
    if (!v.is_number_integer() || v.get<int>() < 0 || v.get<int>() > 5) throw bad("axis_map", "entries are device axes 0..5 (tx ty tz rx ry rz)");
    out = v.get<int>();
  });
  six("sensitivity", c.sensitivity, [&](const nlohmann::json& v, double& out) {
    if (!v.is_number() || v.get<double>() < 0.0 || v.get<double>() > 10.0) throw bad("sensitivity", "entries are numbers in [0, 10]");
    out = v.get<double>();
  });
  six("invert", c.invert, [&](const nlohmann::json& v, bool& out) {
    if (!v.is_boolean()) throw bad("invert", "entries are true or false");
    out = v.get<bool>();
  });
  for (const char* key : {"gripper_button", "record_button"}) {
    if (!j.contains(key)) continue;
    if (!j[key].is_number_integer() || j[key].get<int>() < 0) throw bad(key, "must be a button number (0, 1, ...)");
    (std::string(key) == "gripper_button" ? c.gripper_button : c.record_button) = j[key].get<int>();
  }
  for (const auto& item : j.items()) {
    static const char* known[] = {"full_scale", "dead_zone", "timeout_s", "linear_speed_mps", "angular_speed_radps",
                                  "axis_map", "sensitivity", "invert", "gripper_button", "record_button"};
    const std::string key = item.key();
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) == std::end(known)) {
      throw bad(key, "is not a SpaceMouse setting");
    }
  }
  return c;
}

TeleopCommand SpaceMouseCommand(const std::array<int, 6>& raw, const SpaceMouseConfig& c) {
  std::array<double, 6> out{};
  for (std::size_t k = 0; k < 6; ++k) {
    double v = std::clamp(raw[static_cast<std::size_t>(c.axis_map[k])] / c.full_scale, -1.0, 1.0);
    const double mag = std::abs(v) <= c.dead_zone ? 0.0 : (std::abs(v) - c.dead_zone) / (1.0 - c.dead_zone);
    v = std::copysign(mag, v) * c.sensitivity[k] * (c.invert[k] ? -1.0 : 1.0);
    out[k] = std::clamp(v, -1.0, 1.0);
  }
  TeleopCommand cmd;
  cmd.linear = c.linear_speed_mps * Eigen::Vector3d(out[0], out[1], out[2]);
  cmd.angular = c.angular_speed_radps * Eigen::Vector3d(out[3], out[4], out[5]);
  return cmd;
}

SpaceMouse::SpaceMouse(SpaceMouseConfig config) : config_(config) {
  if (g_instances.fetch_add(1) != 0) {
    g_instances.fetch_sub(1);
    throw std::logic_error("one SpaceMouse per process (libspnav holds a single connection)");
  }
  TryConnect();
}

SpaceMouse::~SpaceMouse() {
  if (connected_) spnav_close();
  g_instances.fetch_sub(1);
}

void SpaceMouse::TryConnect() {
  last_try_ = std::chrono::steady_clock::now();
  const std::string path = SocketPath();
  // libspnav leaks a little on each failed open: only try where a socket exists.
  if (!IsSocket(path) || spnav_open() != 0) {
    status_ = "no spacenavd (no daemon at " + path + "); the keyboard keeps working";
    return;
  }
  connected_ = true;
  raw_ = {};
  status_ = "spacenavd at " + path + " (protocol " + std::to_string(std::max(0, spnav_protocol())) + ")";
  LogInfo("SpaceMouse: " + status_);
}

void SpaceMouse::Disconnect(const std::string& why) {
  spnav_close();
  connected_ = false;
  raw_ = {};
  status_ = why + "; the keyboard keeps working";
  LogWarning("SpaceMouse: " + why);
}

TeleopCommand SpaceMouse::Poll() {
  const auto now = std::chrono::steady_clock::now();
  events_last_poll_ = 0;
  TeleopCommand cmd;
  cmd.tick = ++tick_;
  if (!connected_ && now - last_try_ >= std::chrono::seconds(1)) TryConnect();
  if (!connected_) return cmd;
  // A readable socket with nothing in it is the daemon gone.
  pollfd p{spnav_fd(), POLLIN, 0};
  if (::poll(&p, 1, 0) > 0) {
    char byte = 0;
    if ((p.revents & (POLLHUP | POLLERR)) != 0 || ::recv(p.fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT) == 0) {
      Disconnect("spacenavd went away");
      return cmd;
    }
  }
  // A daemon that floods the socket must not hold the frame: at most this
  // many events a poll (a second of a 1 kHz device); the rest wait a frame.
  constexpr int kMaxEventsPerPoll = 1000;
  spnav_event ev{};
  while (events_last_poll_ < kMaxEventsPerPoll && spnav_poll_event(&ev) != 0) {
    ++events_last_poll_;
    if (ev.type == SPNAV_EVENT_MOTION) {
      raw_ = {ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz};
      last_motion_ = now;
    } else if (ev.type == SPNAV_EVENT_BUTTON && ev.button.press != 0) {
      if (ev.button.bnum == config_.gripper_button) cmd.toggle_gripper = true;
      if (ev.button.bnum == config_.record_button) cmd.toggle_record = true;
    }
  }
  events_total_ += static_cast<std::uint64_t>(events_last_poll_);
  if (std::chrono::duration<double>(now - last_motion_).count() > config_.timeout_s) raw_ = {};
  const TeleopCommand motion = SpaceMouseCommand(raw_, config_);
  cmd.linear = motion.linear;
  cmd.angular = motion.angular;
  return cmd;
}

TeleopCommand RotateAboutVertical(const TeleopCommand& command, double heading_rad) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  TeleopCommand out = command;
  out.linear = R * command.linear;
  out.angular = R * command.angular;
  return out;
}

}  // namespace pac
