#pragma once
// A 3Dconnexion SpaceMouse through spacenavd, with libspnav (which heeds
// SPNAV_SOCKET, then /etc/spnavrc's socket = ..., then /var/run/spnav.sock).
// Each Poll drains every queued event and keeps the latest motion, so a
// backlog never turns into seconds of lag; the command is zero once no motion
// came for a timeout. No daemon is not an error: Poll says so in status() and
// tries again every second, so a daemon started later is picked up.
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

#include "devices/command.h"

namespace pac {

// Device axes in libspnav's order: tx ty tz rx ry rz (x right, y up, z towards the user).
struct SpaceMouseConfig {
  double full_scale = 350.0;          // raw reading at full deflection (spacenavd's usual range)
  double dead_zone = 0.08;            // fraction of full scale under which an axis reads zero
  double timeout_s = 0.15;            // no motion event for this long: the command is zero
  double linear_speed_mps = 0.15;     // at full deflection
  double angular_speed_radps = 0.8;
  // Command axis k (forward, left, up, roll, pitch, yaw) reads device axis
  // axis_map[k] (0..5 as above), times sensitivity[k], negated where invert[k].
  std::array<int, 6> axis_map{2, 0, 1, 5, 3, 4};
  std::array<double, 6> sensitivity{1, 1, 1, 1, 1, 1};
  std::array<bool, 6> invert{true, true, false, true, true, false};
  int gripper_button = 0;             // left button: the gripper (grasp: execute the grasp)
  int record_button = 1;              // right button: start or stop recording

  // Keys as above ("full_scale", "dead_zone", "axis_map", ...), any subset;
  // throws InputError naming the file and the key that is wrong.
  static SpaceMouseConfig Load(const std::filesystem::path& file);
};

// One motion reading (raw device axes) as a twist: dead zone (rescaled so
// motion starts from zero at its edge), mapping, inversion, sensitivity,
// clamped to full scale.
TeleopCommand SpaceMouseCommand(const std::array<int, 6>& raw, const SpaceMouseConfig& config);

class SpaceMouse {
 public:
  explicit SpaceMouse(SpaceMouseConfig config = {});
  ~SpaceMouse();
  SpaceMouse(const SpaceMouse&) = delete;
  SpaceMouse& operator=(const SpaceMouse&) = delete;

  // Call once per tick. Button presses become edges in the returned command.
  TeleopCommand Poll();
  bool connected() const { return connected_; }
  // For the panel: connected (and the protocol), or why not.
  const std::string& status() const { return status_; }
  int events_last_poll() const { return events_last_poll_; }
  std::uint64_t events_total() const { return events_total_; }
  const SpaceMouseConfig& config() const { return config_; }

 private:
  void TryConnect();
  void Disconnect(const std::string& why);

  SpaceMouseConfig config_;
  bool connected_ = false;
  std::string status_;
  std::array<int, 6> raw_{};
  std::chrono::steady_clock::time_point last_motion_{}, last_try_{};
  int events_last_poll_ = 0;
  std::uint64_t events_total_ = 0, tick_ = 0;
};

// Rotates a command given in a viewer's frame (forward, left, up) about the
// vertical by the viewer's heading (0: looking along world +x): the
// viewport-frame teleoperation mode.
TeleopCommand RotateAboutVertical(const TeleopCommand& command, double heading_rad);

}  // namespace pac
