#include "core/robot/arm_controller.h"

#include <algorithm>
#include <cmath>

#include "core/sim/world.h"
#include "core/util/error.h"

namespace pac {

Eigen::VectorXd ResolvedRateVelocities(const KinematicChain& chain, const Eigen::VectorXd& q,
                                       const Eigen::Isometry3d& X_BT_target, const Eigen::Matrix<double, 6, 1>& twist_ff,
                                       const Eigen::VectorXd& q_posture, const ResolvedRateConfig& c, double dt) {
  Eigen::Isometry3d X_BT;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  chain.ForwardAndJacobian(q, X_BT, J);
  // Task-space error: position, and orientation as the rotation vector of R_target R^T.
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = c.k_p * (X_BT_target.translation() - X_BT.translation());
  const Eigen::AngleAxisd err(X_BT_target.linear() * X_BT.linear().transpose());
  e.tail<3>() = c.k_o * err.angle() * err.axis();
  const Eigen::Matrix<double, 6, 1> xdot = twist_ff + e;
  // Damped pseudo-inverse J^T (J J^T + lambda^2 I)^-1.
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + c.damping * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::MatrixXd Jpinv = J.transpose() * JJt.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::Index n = q.size();
  const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n) - Jpinv * J;
  Eigen::VectorXd qdot = Jpinv * xdot + N * (c.k_null * (q_posture - q));
  // Velocity limits: scale the whole vector, keeping the direction of motion.
  double scale = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double vmax = c.velocity_scale * chain.velocity_limit()[i];
    if (std::isfinite(vmax) && std::abs(qdot[i]) > vmax) scale = std::min(scale, vmax / std::abs(qdot[i]));
  }
  qdot *= scale;
  // Position limits: never step past them.
  for (Eigen::Index i = 0; i < n; ++i) {
    const double lo = chain.lower()[i] + c.limit_margin, hi = chain.upper()[i] - c.limit_margin;
    if (std::isfinite(lo)) qdot[i] = std::max(qdot[i], std::min(0.0, (lo - q[i]) / dt));
    if (std::isfinite(hi)) qdot[i] = std::min(qdot[i], std::max(0.0, (hi - q[i]) / dt));
  }
  return qdot;
}

double SmoothStep(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * (3.0 - 2.0 * tau);
}

double SmoothStepRate(double tau) { return tau <= 0.0 || tau >= 1.0 ? 0.0 : 6.0 * tau * (1.0 - tau); }

Eigen::Isometry3d CartesianMove::At(double t) const {
  const double s = SmoothStep(duration_s > 0 ? t / duration_s : 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1.0 - s) * X_start.translation() + s * X_goal.translation();
  X.linear() = Eigen::Quaterniond(X_start.linear()).slerp(s, Eigen::Quaterniond(X_goal.linear())).toRotationMatrix();
  return X;
}

Eigen::Matrix<double, 6, 1> CartesianMove::TwistAt(double t) const {
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
  if (duration_s <= 0) return v;
  const double sdot = SmoothStepRate(t / duration_s) / duration_s;
  const Eigen::AngleAxisd d(X_goal.linear() * X_start.linear().transpose());
  v.head<3>() = sdot * (X_goal.translation() - X_start.translation());
  v.tail<3>() = sdot * d.angle() * d.axis();
  return v;
}

ArmController::ArmController(const World& world, Config config)
    : config_(std::move(config)),
      chain_(*world.robot(config_.robot).model, config_.base_link, config_.tool_link),
      X_WB_(world.robot(config_.robot).X_WB) {
  const RobotModel& m = *world.robot(config_.robot).model;
  const std::vector<int> actuated = m.ActuatedJoints();
  num_coords_ = static_cast<int>(actuated.size());
  auto coordinate_of = [&](int joint) {
    const auto it = std::find(actuated.begin(), actuated.end(), joint);
    if (it == actuated.end()) throw UsageError("joint '" + m.joints[static_cast<std::size_t>(joint)].name + "' is not actuated");
    return static_cast<int>(it - actuated.begin());
  };
  for (int i = 0; i < chain_.dof(); ++i) arm_coords_.push_back(coordinate_of(chain_.joint(i)));
  if (!config_.gripper_joint.empty()) gripper_coord_ = coordinate_of(m.JointIndex(config_.gripper_joint));
  if (config_.q_posture.size() == 0) {
    const Eigen::VectorXd q = world.JointPositions(config_.robot);
    config_.q_posture.resize(chain_.dof());
    for (int i = 0; i < chain_.dof(); ++i) config_.q_posture[i] = q[arm_coords_[static_cast<std::size_t>(i)]];
  }
  Hold(world);
}

Eigen::Isometry3d ArmController::ToolPose(const World& world) const {
  const Eigen::VectorXd q = world.JointPositions(config_.robot);
  Eigen::VectorXd qa(chain_.dof());
  for (int i = 0; i < chain_.dof(); ++i) qa[i] = q[arm_coords_[static_cast<std::size_t>(i)]];
  return X_WB_ * chain_.Forward(qa);
}

void ArmController::MoveTo(const World& world, const Eigen::Isometry3d& X_WT, double duration_s) {
  move_.X_start = X_WB_.inverse() * ToolPose(world);
  move_.X_goal = X_WB_.inverse() * X_WT;
  move_.duration_s = duration_s;
  move_start_s_ = world.time_s();
}

void ArmController::Hold(const World& world) { MoveTo(world, ToolPose(world), 0.0); }

void ArmController::OpenGripper() {
  gripper_hold_.reset();
  gripper_velocity_ = config_.gripper_speed_mps;
}

void ArmController::HoldGripper(double opening_m) {
  gripper_hold_ = 0.5 * opening_m;
  force_override_ = config_.gripper_force_n;
}

void ArmController::CloseGripper(double force_n) {
  gripper_hold_.reset();
  gripper_velocity_ = -config_.gripper_speed_mps;
  force_override_ = force_n > 0 ? force_n : config_.gripper_force_n;
}

bool ArmController::move_done(const World& world) const { return world.time_s() - move_start_s_ >= move_.duration_s; }

double ArmController::GripperOpening(const World& world) const {
  if (gripper_coord_ < 0) return 0.0;
  return 2.0 * world.JointPositions(config_.robot)[gripper_coord_];
}

void ArmController::Update(World& world) {
  const double dt = world.scene().world.time_step_s;
  // The target a step ahead, so the feedback acts on where the arm should be next.
  const double t = world.time_s() - move_start_s_ + dt;
  const Eigen::VectorXd q = world.JointPositions(config_.robot);
  Eigen::VectorXd qa(chain_.dof());
  for (int i = 0; i < chain_.dof(); ++i) qa[i] = q[arm_coords_[static_cast<std::size_t>(i)]];
  const Eigen::VectorXd qdot_arm =
      ResolvedRateVelocities(chain_, qa, move_.At(t), move_.TwistAt(t), config_.q_posture, config_.rate, dt);
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(num_coords_);
  for (int i = 0; i < chain_.dof(); ++i) qdot[arm_coords_[static_cast<std::size_t>(i)]] = qdot_arm[i];
  if (gripper_coord_ >= 0) {
    if (gripper_hold_) {
      // Proportional hold (gain 100 /s), at most the gripper's speed, within the force limit.
      const double v = 100.0 * (*gripper_hold_ - q[gripper_coord_]);
      qdot[gripper_coord_] = std::clamp(v, -config_.gripper_speed_mps, config_.gripper_speed_mps);
      world.SetJointMaxEffort(config_.robot, gripper_coord_, force_override_);
    } else {
      qdot[gripper_coord_] = gripper_velocity_;
      world.SetJointMaxEffort(config_.robot, gripper_coord_, gripper_velocity_ < 0 ? force_override_ : 0.0);
    }
  }
  world.SetJointVelocityTargets(config_.robot, qdot);
}

}  // namespace pac
