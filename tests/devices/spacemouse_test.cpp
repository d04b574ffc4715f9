// The SpaceMouse client against a fake spacenavd (libspnav's real wire
// protocol on a UNIX socket), its mapping and its config file; the gamepad
// mapping; the key scripts of headless teleoperation.
#include "devices/spacemouse.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <thread>

#include "core/util/error.h"
#include "devices/gamepad.h"
#include "devices/keyboard_jog.h"
#include "tests/support/fake_spacenavd.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

TEST(SpaceMouseTest, DeadZoneMappingInversionAndSensitivity) {
  SpaceMouseConfig c;
  // Inside the dead zone: nothing.
  EXPECT_TRUE(SpaceMouseCommand({20, -20, 25, 10, 0, -15}, c).linear.isZero());
  // Full deflection away from the user (-z) is full speed forward (+x); right (+x) is -y; up (+y) is +z.
  TeleopCommand f = SpaceMouseCommand({0, 0, -350, 0, 0, 0}, c);
  EXPECT_TRUE(f.linear.isApprox(Eigen::Vector3d(c.linear_speed_mps, 0, 0))) << f.linear.transpose();
  f = SpaceMouseCommand({350, 700, 0, 0, 0, 0}, c);  // beyond full scale is clamped
  EXPECT_TRUE(f.linear.isApprox(Eigen::Vector3d(0, -c.linear_speed_mps, c.linear_speed_mps))) << f.linear.transpose();
  // Twisting the cap (ry) is yaw.
  EXPECT_TRUE(SpaceMouseCommand({0, 0, 0, 0, 350, 0}, c).angular.isApprox(Eigen::Vector3d(0, 0, c.angular_speed_radps)));
  // Motion starts from zero at the dead zone's edge, and sensitivity and inversion apply per axis.
  const double edge = c.dead_zone * c.full_scale;
  EXPECT_NEAR(SpaceMouseCommand({0, 0, -static_cast<int>(edge + 35), 0, 0, 0}, c).linear.x(),
              c.linear_speed_mps * 35 / (c.full_scale * (1 - c.dead_zone)), 1e-3);
  c.sensitivity[0] = 0.5;
  c.invert[0] = false;
  EXPECT_NEAR(SpaceMouseCommand({0, 0, -350, 0, 0, 0}, c).linear.x(), -0.5 * c.linear_speed_mps, 1e-12);
}

TEST(SpaceMouseTest, ConfigFileLoadsAndNamesWhatIsWrong) {
  const auto dir = test::OutputDir("spacemouse_config");
  std::ofstream(dir / "ok.json") << R"({"dead_zone": 0.2, "axis_map": [0, 1, 2, 3, 4, 5], "invert": [false, false, false, false, false, true], "record_button": 3})";
  const SpaceMouseConfig c = SpaceMouseConfig::Load(dir / "ok.json");
  EXPECT_EQ(c.dead_zone, 0.2);
  EXPECT_EQ(c.axis_map[2], 2);
  EXPECT_TRUE(c.invert[5]);
  EXPECT_EQ(c.record_button, 3);
  EXPECT_EQ(c.full_scale, 350.0);  // untouched keys keep their defaults
  const auto expect_error = [&](const std::string& text, const std::string& needle) {
    std::ofstream(dir / "bad.json") << text;
    try {
      SpaceMouseConfig::Load(dir / "bad.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("{\"dead_zone\": 2}", "'dead_zone' must be in");
  expect_error("{\"axis_map\": [0, 1, 2]}", "'axis_map' must be a list of 6");
  expect_error("{\"axis_map\": [0, 1, 2, 3, 4, 9]}", "device axes 0..5");
  expect_error("{\"deadzone\": 0.1}", "'deadzone' is not a SpaceMouse setting");
  expect_error("{dead", "not JSON");
  EXPECT_THROW(SpaceMouseConfig::Load(dir / "missing.json"), InputError);
}

TEST(SpaceMouseTest, ADaemonThatAppearsLaterIsPickedUpAndOneThatGoesIsSaid) {
  const auto socket = test::FakeSpacenavd::SocketPath("spacemouse_hotplug");
  ::setenv("SPNAV_SOCKET", socket.c_str(), 1);
  SpaceMouse mouse;
  EXPECT_FALSE(mouse.connected());
  EXPECT_NE(mouse.status().find("no spacenavd"), std::string::npos) << mouse.status();
  EXPECT_TRUE(mouse.Poll().linear.isZero());

  test::FakeSpacenavd daemon(socket);
  daemon.AddMotion(0.2, 5.0, {0, 0, -350, 0, 0, 0});
  daemon.AddButton(0.3, 0);
  daemon.Start();
  bool moved = false, gripper = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline && !(moved && gripper)) {
    const TeleopCommand c = mouse.Poll();
    moved = moved || c.linear.x() > 0.1;
    gripper = gripper || c.toggle_gripper;
    std::this_thread::sleep_for(std::chrono::milliseconds(16));
  }
  EXPECT_TRUE(mouse.connected()) << mouse.status();
  EXPECT_TRUE(moved);
  EXPECT_TRUE(gripper);
  daemon.Stop();
  for (int i = 0; i < 10 && mouse.connected(); ++i) {
    mouse.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_FALSE(mouse.connected());
  EXPECT_NE(mouse.status().find("went away"), std::string::npos) << mouse.status();
  EXPECT_TRUE(mouse.Poll().linear.isZero());
  ::unsetenv("SPNAV_SOCKET");
}

TEST(SpaceMouseTest, ViewportFrameTurnsTheCommandWithTheView) {
  TeleopCommand c;
  c.linear = Eigen::Vector3d(0.1, 0, 0.05);
  c.angular = Eigen::Vector3d(0, 0, 0.3);
  const TeleopCommand r = RotateAboutVertical(c, M_PI / 2);  // the viewer looks along +y
  EXPECT_TRUE(r.linear.isApprox(Eigen::Vector3d(0, 0.1, 0.05), 1e-12)) << r.linear.transpose();
  EXPECT_TRUE(r.angular.isApprox(c.angular, 1e-12));
}

TEST(GamepadTest, SticksTriggersAndButtonEdges) {
  GamepadConfig cfg;
  GamepadState s, prev;
  EXPECT_TRUE(GamepadCommand(s, prev, cfg).linear.isZero());
  s.axes[1] = -1.0f;  // left stick pushed up: forward
  s.axes[5] = 1.0f;   // right trigger: up
  s.axes[2] = 0.1f;   // inside the dead zone
  s.buttons[0] = 1;
  TeleopCommand c = GamepadCommand(s, prev, cfg);
  EXPECT_TRUE(c.linear.isApprox(Eigen::Vector3d(cfg.linear_speed_mps, 0, cfg.linear_speed_mps))) << c.linear.transpose();
  EXPECT_EQ(c.angular.z(), 0.0);
  EXPECT_TRUE(c.toggle_gripper);
  EXPECT_FALSE(GamepadCommand(s, s, cfg).toggle_gripper);  // held, not pressed again
}

TEST(KeyScriptTest, HeldKeysAndTapsAtTheirTimes) {
  const KeyScript s = KeyScript::Parse("# comment\n0.5 1.5 w shift\n1.0 1.0 g\n2 2 up right\n", "test");
  EXPECT_FALSE(s.HeldAt(0.4).held[0]);
  EXPECT_TRUE(s.HeldAt(0.5).held[0]);
  EXPECT_TRUE(s.HeldAt(1.0).fast);
  EXPECT_FALSE(s.HeldAt(1.5).held[0]);
  EXPECT_FALSE(s.TapsIn(0.0, 0.99).gripper);
  EXPECT_TRUE(s.TapsIn(0.99, 1.01).gripper);
  EXPECT_EQ(s.TapsIn(1.9, 2.1).primitives, (std::vector<int>{0, 3}));
  EXPECT_THROW(KeyScript::Parse("1 0 w\n", "test"), InputError);
  EXPECT_THROW(KeyScript::Parse("a b w\n", "test"), InputError);
  EXPECT_THROW(KeyScript::Parse("0 1\n", "test"), InputError);
}

}  // namespace
}  // namespace pac
