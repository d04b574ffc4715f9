#include "core/robot/kinematics.h"

#include <algorithm>
#include <limits>

#include "core/util/error.h"

namespace pac {

KinematicChain::KinematicChain(const RobotModel& model, const std::string& base_link, const std::string& tip_link,
                               const Eigen::Isometry3d& X_tip_T)
    : X_tip_T_(X_tip_T) {
  const int base = model.LinkIndex(base_link);
  std::vector<int> path;  // joints from tip up to base
  for (int link = model.LinkIndex(tip_link); link != base;) {
    const int j = model.links[static_cast<std::size_t>(link)].parent_joint;
    if (j < 0) throw UsageError("robot '" + model.name + "': link '" + tip_link + "' is not below '" + base_link + "'");
    path.push_back(j);
    link = model.joints[static_cast<std::size_t>(j)].parent_link;
  }
  std::reverse(path.begin(), path.end());
  for (const int j : path) {
    const JointDesc& jd = model.joints[static_cast<std::size_t>(j)];
    if (jd.mimic) throw UsageError("robot '" + model.name + "': joint '" + jd.name + "' in the chain is a mimic");
    Step s{jd.X_PJ, -1, jd.type, jd.axis_J};
    if (jd.movable()) {
      s.coordinate = static_cast<int>(movable_.size());
      movable_.push_back(j);
      names_.push_back(jd.name);
      prismatic_.push_back(jd.type == JointType::kPrismatic);
    }
    steps_.push_back(s);
  }
  const auto n = static_cast<Eigen::Index>(movable_.size());
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointDesc& jd = model.joints[static_cast<std::size_t>(movable_[static_cast<std::size_t>(i)])];
    lower_[i] = jd.limited() ? jd.lower : -kInf;
    upper_[i] = jd.limited() ? jd.upper : kInf;
    velocity_[i] = jd.velocity_limit > 0 ? jd.velocity_limit : kInf;
  }
}

Eigen::Isometry3d KinematicChain::Forward(const Eigen::VectorXd& q) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const Step& s : steps_) {
    X = X * s.X_PJ;
    if (s.coordinate < 0) continue;
    const double qi = q[s.coordinate];
    if (s.type == JointType::kPrismatic) {
      X.translate(qi * s.axis_J);
    } else {
      X.rotate(Eigen::AngleAxisd(qi, s.axis_J));
    }
  }
  return X * X_tip_T_;
}

void KinematicChain::ForwardAndJacobian(const Eigen::VectorXd& q, Eigen::Isometry3d& X_BT,
                                        Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const {
  J.setZero(6, dof());
  // Joint origins and axes in the base frame, then the tool position.
  std::vector<Eigen::Vector3d> origins(movable_.size()), axes(movable_.size());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const Step& s : steps_) {
    X = X * s.X_PJ;
    if (s.coordinate < 0) continue;
    const auto c = static_cast<std::size_t>(s.coordinate);
    origins[c] = X.translation();
    axes[c] = X.linear() * s.axis_J;
    const double qi = q[s.coordinate];
    if (s.type == JointType::kPrismatic) {
      X.translate(qi * s.axis_J);
    } else {
      X.rotate(Eigen::AngleAxisd(qi, s.axis_J));
    }
  }
  X_BT = X * X_tip_T_;
  const Eigen::Vector3d p = X_BT.translation();
  for (std::size_t c = 0; c < movable_.size(); ++c) {
    const auto i = static_cast<Eigen::Index>(c);
    if (prismatic_[c]) {
      J.block<3, 1>(0, i) = axes[c];
    } else {
      J.block<3, 1>(0, i) = axes[c].cross(p - origins[c]);
      J.block<3, 1>(3, i) = axes[c];
    }
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> KinematicChain::Jacobian(const Eigen::VectorXd& q) const {
  Eigen::Isometry3d X;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  ForwardAndJacobian(q, X, J);
  return J;
}

}  // namespace pac
