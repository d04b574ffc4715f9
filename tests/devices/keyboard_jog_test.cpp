#include "devices/keyboard_jog.h"

#include <gtest/gtest.h>

namespace pac {
namespace {

TEST(KeyboardJogTest, KeysMapToSignedAxesAndShiftSpeedsUp) {
  KeyboardJogConfig cfg;
  JogKeyState keys;
  EXPECT_TRUE(KeyboardJogCommand(keys, cfg).linear.isZero());
  keys.held[static_cast<std::size_t>(JogKey::kXPlus)] = true;
  keys.held[static_cast<std::size_t>(JogKey::kZMinus)] = true;
  keys.held[static_cast<std::size_t>(JogKey::kYawPlus)] = true;
  TeleopCommand c = KeyboardJogCommand(keys, cfg);
  EXPECT_TRUE(c.linear.isApprox(Eigen::Vector3d(cfg.linear_speed_mps, 0, -cfg.linear_speed_mps)));
  EXPECT_TRUE(c.angular.isApprox(Eigen::Vector3d(0, 0, cfg.angular_speed_radps)));
  keys.fast = true;
  c = KeyboardJogCommand(keys, cfg);
  EXPECT_NEAR(c.linear.x(), cfg.fast_factor * cfg.linear_speed_mps, 1e-12);
  // Opposite keys cancel.
  keys.held[static_cast<std::size_t>(JogKey::kXMinus)] = true;
  EXPECT_EQ(KeyboardJogCommand(keys, cfg).linear.x(), 0.0);
  EXPECT_EQ(KeyboardJogHelp().size(), 7u);
}

}  // namespace
}  // namespace pac
