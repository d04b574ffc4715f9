#pragma once
// Cartesian control of an arm in a World: resolved-rate (Jacobian) control of
// the tool frame with a null-space posture term, time-scaled Cartesian moves,
// and a parallel gripper that opens and closes with a force limit.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/robot/kinematics.h"

namespace pac {

class World;

struct ResolvedRateConfig {
  double k_p = 20.0;          // 1/s, position error gain (the paper's; docs/TASKS.md)
  double k_o = 5.0;           // 1/s, orientation error gain (the paper's; docs/TASKS.md)
  double k_null = 2.0;        // 1/s, pull towards the posture in the null space
  double damping = 1e-4;      // damped least-squares lambda^2, for near-singular poses
  double limit_margin = 0.01; // rad or m kept clear of each joint limit
  double velocity_scale = 1.0;  // fraction of the URDF velocity limits used
};

// qdot = pinv(J) (twist_ff + [k_p e_pos; k_o e_orn]) + (I - pinv(J) J) k_null (q_posture - q),
// scaled uniformly to the velocity limits, then clipped so that one step of
// dt keeps every joint inside its limits (less the margin). Frames: the
// chain's base B; twist_ff is [v; w] of the tool in B.
Eigen::VectorXd ResolvedRateVelocities(const KinematicChain& chain, const Eigen::VectorXd& q,
                                       const Eigen::Isometry3d& X_BT_target, const Eigen::Matrix<double, 6, 1>& twist_ff,
                                       const Eigen::VectorXd& q_posture, const ResolvedRateConfig& config, double dt);

// s(tau) = 3 tau^2 - 2 tau^3 on [0, 1], and its derivative.
double SmoothStep(double tau);
double SmoothStepRate(double tau);

// A straight-line Cartesian move with the smooth time scaling: position
// interpolated linearly, orientation by slerp.
struct CartesianMove {
  Eigen::Isometry3d X_start, X_goal;
  double duration_s = 1.0;

  Eigen::Isometry3d At(double t) const;
  Eigen::Matrix<double, 6, 1> TwistAt(double t) const;  // [v; w] in the start/goal frame
};

// Drives one robot of a World that has an arm chain (base -> tool link) and,
// optionally, a gripper coordinate. Call Update once before each physics step.
class ArmController {
 public:
  struct Config {
    int robot = 0;
    std::string base_link = "panda_link0";
    std::string tool_link = "panda_grasptarget";
    std::string gripper_joint = "panda_finger_joint1";  // empty: no gripper
    Eigen::VectorXd q_posture;      // default: the robot's configuration at construction
    ResolvedRateConfig rate;
    double gripper_speed_mps = 0.1;  // per finger
    double gripper_force_n = 20.0;   // per finger, the paper's (docs/TASKS.md)
  };

  ArmController(const World& world, Config config);

  // Starts a Cartesian move of the tool to X_WT (world frame) over `duration_s`.
  void MoveTo(const World& world, const Eigen::Isometry3d& X_WT, double duration_s);
  // Holds the current tool pose.
  void Hold(const World& world);
  void OpenGripper();
  void CloseGripper(double force_n = 0.0);  // 0: the configured force
  // Keeps the fingers `opening_m` apart (a proportional hold, within the force limit).
  void HoldGripper(double opening_m);

  // Sets the motors' velocity targets for the next step at time world.time_s().
  void Update(World& world);

  bool move_done(const World& world) const;
  Eigen::Isometry3d ToolPose(const World& world) const;  // X_WT
  double GripperOpening(const World& world) const;       // distance between the fingers, m
  const KinematicChain& chain() const { return chain_; }
  int arm_dof() const { return chain_.dof(); }

 private:
  Config config_;
  KinematicChain chain_;
  Eigen::Isometry3d X_WB_;      // the robot's base in the world
  std::vector<int> arm_coords_;  // robot coordinate of each chain joint
  int gripper_coord_ = -1;
  int num_coords_ = 0;
  CartesianMove move_;
  double move_start_s_ = 0.0;
  double gripper_velocity_ = 0.0;  // m/s per finger; > 0 opens
  std::optional<double> gripper_hold_;  // finger position to hold, m (HoldGripper)
  double force_override_ = 0.0;    // N per finger while closing
};

}  // namespace pac
