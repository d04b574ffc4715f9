#pragma once
// A robot description as plain data, read from URDF: links (inertials,
// visuals, collision shapes) and the joints between them. Frames follow URDF:
// a child link's frame is its parent joint's frame.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/geometry.h"

namespace pac {

struct LinkCollision {
  Shape shape;  // meshes: their convex hull, or a compound of hulls for concave ones (decompose.h)
  Eigen::Isometry3d X_LC = Eigen::Isometry3d::Identity();
};

struct LinkDesc {
  std::string name;
  double mass_kg = 0.0;
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();  // inertial frame (COM) in the link frame
  Eigen::Matrix3d inertia_I = Eigen::Matrix3d::Zero();     // kg m^2, about the COM, in the inertial frame
  std::vector<Visual> visuals;  // X_BV in the link frame
  std::vector<LinkCollision> collisions;
  int parent_joint = -1;  // -1 for the root
};

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

struct JointMimic {
  int joint = -1;          // the joint this one follows
  double multiplier = 1.0;
  double offset = 0.0;     // q = multiplier * q_joint + offset
};

struct JointDesc {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  // joint frame in the parent link frame
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();       // unit axis in the joint frame
  double lower = 0.0, upper = 0.0;  // rad or m; continuous joints: unlimited
  double velocity_limit = 0.0;      // rad/s or m/s; 0: none given
  double effort_limit = 0.0;        // N m or N; 0: none given
  double damping = 0.0, friction = 0.0;
  std::optional<JointMimic> mimic;

  bool movable() const { return type != JointType::kFixed; }
  bool limited() const { return type == JointType::kRevolute || type == JointType::kPrismatic; }
};

struct RobotModel {
  std::string name;
  std::filesystem::path source;    // the URDF file
  std::vector<LinkDesc> links;     // parents before children; links[0] is the root
  std::vector<JointDesc> joints;   // joints[links[i].parent_joint] connects link i to its parent

  int LinkIndex(const std::string& link_name) const;    // Throws UsageError naming the robot.
  int JointIndex(const std::string& joint_name) const;  // Throws UsageError naming the robot.
  double TotalMass() const;
  // The movable joints that are not mimics, in model order: the robot's coordinates.
  std::vector<int> ActuatedJoints() const;
};

const char* JointTypeName(JointType type);

// Reads a URDF file. Mesh filenames resolve as: package://NAME/rest against
// each search folder (as NAME/rest, then rest) and the URDF's folder and its
// ancestors; relative paths against the URDF's folder, then the search folders.
// Throws InputError naming the file and the problem (malformed XML, a missing
// mesh, a loop, an unsupported joint type, over 64 MiB, nested over 200 deep, over
// 10000 links).
RobotModel LoadUrdf(const std::filesystem::path& urdf,
                    const std::vector<std::filesystem::path>& search_paths = {});

}  // namespace pac
