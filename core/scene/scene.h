#pragma once
// A scene as plain data: physics settings, bodies and named cameras. Any
// thread can build its own World and renderer state from a copy of it.
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/robot/robot_model.h"
#include "core/scene/camera.h"
#include "core/scene/geometry.h"

namespace pac {

// Physics settings. The paper's: 240 Hz, 150 solver iterations, lateral friction
// 0.3 and spinning friction 0.01 on fingers, table and objects.
struct WorldConfig {
  double time_step_s = 1.0 / 240.0;
  int solver_iterations = 150;       // at most; see solver_residual_threshold
  // The solver stops early once an iteration's squared velocity residual
  // (m^2/s^2, summed over rows) falls below this; 0 runs every iteration.
  // 1e-7 is PyBullet's default (the reference implementation's setting): an
  // arm held by its motors drifts 0.5 mrad in a second, 10% cheaper than
  // always running all 150 iterations. 1e-5 halves the cost again but lets a
  // held arm sag 6 mrad per second.
  double solver_residual_threshold = 1e-7;
  double gravity_mps2 = -9.81;        // along world z
  double lateral_friction = 0.3;      // default per-body coefficient
  double spinning_friction = 0.01;    // default per-body coefficient (torsional), metres
  double rolling_friction = 0.0;      // default per-body coefficient, metres
  double restitution = 0.0;
};

struct BodyDesc {
  std::string name;
  Shape shape;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // initial pose
  double mass_kg = 0.0;                                    // 0: static (fixed) body
  bool kinematic = false;  // mass 0, moved by World::SetBodyPose (a mobile base), seen by overlap queries
  Eigen::Vector3f color = Eigen::Vector3f(0.7f, 0.7f, 0.7f);  // linear RGB in [0, 1]
  std::optional<double> lateral_friction;   // overrides WorldConfig's default
  std::optional<double> spinning_friction;  // overrides WorldConfig's default
  // Drawn instead of `shape` when given (e.g. a mug's smooth mesh over its convex pieces).
  std::vector<Visual> visuals;
  // Principal moments of inertia (kg m^2) about the body frame, which is then
  // the centre of mass with principal axes; default: Bullet's from the shape.
  std::optional<Eigen::Vector3d> inertia_diagonal;
};

// A robot placed in the scene. The model is shared: copies of the scene (one
// per worker) do not parse the URDF again.
struct RobotDesc {
  std::string name;                                        // instance name, e.g. "arm"
  std::shared_ptr<const RobotModel> model;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // pose of the root link
  bool fixed_base = true;
  std::map<std::string, double> initial_q;                 // joint name -> rad or m; others 0
};

struct SceneDesc {
  std::string name;
  WorldConfig world;
  std::vector<BodyDesc> bodies;  // Body i is drawn with mask id i + 1; 0 is "nothing".
  std::vector<RobotDesc> robots; // their links follow the bodies in the mask ids
  std::map<std::string, Camera> cameras;
  double grid_z_m = 0.0;  // height of the viewport's ground grid

  // The index of the body called `name`; throws UsageError if there is none.
  int BodyIndex(const std::string& name) const;
  // The camera called `name`; throws UsageError listing the cameras if absent.
  const Camera& GetCamera(const std::string& name) const;
  void Validate() const;  // Throws UsageError on bad values, naming the body.
};

// What the renderer draws, in mask-id order: the bodies, then every link of
// every robot ("arm/panda_link3").
std::vector<VisualBody> SceneVisualBodies(const SceneDesc& scene);

// JSON form, for config files. Poses are {"xyz": [x, y, z], "rpy": [r, p, y]}
// (metres, radians, URDF's fixed-axis roll-pitch-yaw); a camera may give
// "look_at": {"eye", "target", "up"} instead of "X_WC". Robots are
// {"name", "urdf" (relative to the assets folder, or absolute), "pose",
// "fixed_base", "joints": {"name": q}}.
SceneDesc SceneFromJson(const nlohmann::json& j);
nlohmann::json SceneToJson(const SceneDesc& scene);

// The scenes shipped in assets/scenes/ by name ("tabletop"), or a path to a
// scene JSON file. Errors name the scene or file and list the known names.
SceneDesc LoadScene(const std::string& name_or_path);
std::vector<std::string> BuiltinSceneNames();

// The task camera every scene offers under this name.
inline constexpr const char* kTaskCamera = "task";

}  // namespace pac
