#include "core/robot/arm_controller.h"

#include <gtest/gtest.h>

#include "core/sim/world.h"
#include "core/util/assets.h"

namespace pac {
namespace {

constexpr double kDeg = M_PI / 180.0;

SceneDesc ArmScene() {
  SceneDesc s;
  s.name = "arm";
  RobotDesc r;
  r.name = "arm";
  r.model = std::make_shared<RobotModel>(LoadUrdf(AssetPath("robots/panda_like/panda_like.urdf")));
  // A ready pose: elbow up, hand pointing down.
  const double q[7] = {0, -0.785, 0, -2.356, 0, 1.571, 0.785};
  for (int i = 0; i < 7; ++i) r.initial_q["panda_joint" + std::to_string(i + 1)] = q[i];
  r.initial_q["panda_finger_joint1"] = 0.04;
  s.robots.push_back(r);
  return s;
}

TEST(SmoothStepTest, StartsAndEndsAtRest) {
  EXPECT_DOUBLE_EQ(SmoothStep(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothStep(1.0), 1.0);
  EXPECT_DOUBLE_EQ(SmoothStep(0.5), 0.5);
  EXPECT_DOUBLE_EQ(SmoothStepRate(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothStepRate(1.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothStepRate(0.5), 1.5);
}

// Moves the tool to `goal` in `duration` and reports the final errors; checks the limits at every step.
void MoveAndCheck(const Eigen::Isometry3d& goal_offset_W, double duration, double settle) {
  World w(ArmScene());
  ArmController arm(w, ArmController::Config{});
  const Eigen::Isometry3d start = arm.ToolPose(w);
  const Eigen::Isometry3d goal = goal_offset_W * start;
  arm.MoveTo(w, goal, duration);
  const auto& lo = arm.chain().lower();
  const auto& hi = arm.chain().upper();
  const int steps = static_cast<int>((duration + settle) / w.scene().world.time_step_s);
  for (int k = 0; k < steps; ++k) {
    arm.Update(w);
    w.Step();
    const Eigen::VectorXd q = w.JointPositions(0).head(7);
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(q[i], lo[i]) << "joint " << i + 1 << " below its limit at step " << k;
      ASSERT_LE(q[i], hi[i]) << "joint " << i + 1 << " above its limit at step " << k;
    }
  }
  EXPECT_LE(duration + settle, 2.0);
  const Eigen::Isometry3d X = arm.ToolPose(w);
  EXPECT_LT((X.translation() - goal.translation()).norm(), 2e-3) << "position error";
  EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * goal.linear()).angle(), 1.0 * kDeg) << "orientation error";
}

TEST(ArmControllerTest, ReachesATranslatedAndTurnedTargetWithinTwoSeconds) {
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.15, -0.12, -0.2);
  MoveAndCheck(offset, 1.2, 0.6);
}

TEST(ArmControllerTest, ReachesATargetRotatedAboutTheToolAxis) {
  // 60 degrees of yaw about the vertical through the tool, and 10 cm sideways.
  World w(ArmScene());
  ArmController arm(w, ArmController::Config{});
  const Eigen::Vector3d p = arm.ToolPose(w).translation();
  Eigen::Isometry3d offset = Eigen::Translation3d(p + Eigen::Vector3d(0, 0.1, 0)) *
                             Eigen::AngleAxisd(60 * kDeg, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-p);
  MoveAndCheck(offset, 1.2, 0.6);
}

TEST(ArmControllerTest, NeverPassesAJointLimit) {
  // Asking for a pose far out of reach drives joints into their limits: they must stop there.
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);
  World w(ArmScene());
  ArmController arm(w, ArmController::Config{});
  arm.MoveTo(w, offset * arm.ToolPose(w), 0.5);
  for (int k = 0; k < 480; ++k) {
    arm.Update(w);
    w.Step();
    const Eigen::VectorXd q = w.JointPositions(0).head(7);
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(q[i], arm.chain().lower()[i]);
      ASSERT_LE(q[i], arm.chain().upper()[i]);
    }
  }
}

TEST(ArmControllerTest, GripperOpensAndCloses) {
  World w(ArmScene());
  ArmController arm(w, ArmController::Config{});
  EXPECT_NEAR(arm.GripperOpening(w), 0.08, 1e-6);
  arm.CloseGripper();
  for (int k = 0; k < 240; ++k) {
    arm.Update(w);
    w.Step();
  }
  EXPECT_LT(arm.GripperOpening(w), 0.002);
  arm.OpenGripper();
  for (int k = 0; k < 240; ++k) {
    arm.Update(w);
    w.Step();
  }
  EXPECT_GT(arm.GripperOpening(w), 0.078);
}

}  // namespace
}  // namespace pac
