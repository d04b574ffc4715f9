#pragma once
// Conversions between Bullet's and Eigen's types (Bullet is single precision here).
#include <Eigen/Geometry>
#include <LinearMath/btTransform.h>

namespace pac {

inline btVector3 ToBt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
inline Eigen::Vector3d FromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return btTransform(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                                  static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w())),
                     ToBt(Eigen::Vector3d(X.translation())));
}

inline Eigen::Isometry3d FromBt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  X.translation() = FromBt(t.getOrigin());
  return X;
}

}  // namespace pac
