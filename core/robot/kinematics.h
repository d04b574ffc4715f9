#pragma once
// Kinematics of a serial chain of a RobotModel in Eigen: forward kinematics
// and the geometric Jacobian, from the model's joint frames and axes.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/robot/robot_model.h"

namespace pac {

class KinematicChain {
 public:
  // The chain from `base_link` to `tip_link`; the tool frame T is X_tip_T in
  // the tip link's frame. Its coordinates are the chain's movable joints, base
  // to tip. Throws UsageError if tip is not below base or a joint is a mimic.
  KinematicChain(const RobotModel& model, const std::string& base_link, const std::string& tip_link,
                 const Eigen::Isometry3d& X_tip_T = Eigen::Isometry3d::Identity());

  int dof() const { return static_cast<int>(movable_.size()); }
  // Model joint index of coordinate i.
  int joint(int i) const { return movable_[static_cast<std::size_t>(i)]; }
  const std::vector<std::string>& joint_names() const { return names_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& velocity_limit() const { return velocity_; }  // rad/s; +inf when none given

  // Pose of the tool frame in the base link's frame.
  Eigen::Isometry3d Forward(const Eigen::VectorXd& q) const;
  // Geometric Jacobian in the base frame: [v; w] of the tool frame's origin = J qdot.
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jacobian(const Eigen::VectorXd& q) const;
  // Both at once (the pose the Jacobian is taken at).
  void ForwardAndJacobian(const Eigen::VectorXd& q, Eigen::Isometry3d& X_BT,
                          Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const;

 private:
  struct Step {
    Eigen::Isometry3d X_PJ;  // joint frame in the previous frame
    int coordinate = -1;     // -1 for a fixed joint
    JointType type = JointType::kFixed;
    Eigen::Vector3d axis_J;
  };
  std::vector<Step> steps_;  // base to tip
  Eigen::Isometry3d X_tip_T_;
  std::vector<int> movable_;
  std::vector<bool> prismatic_;  // per coordinate
  std::vector<std::string> names_;
  Eigen::VectorXd lower_, upper_, velocity_;
};

}  // namespace pac
