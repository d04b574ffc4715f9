#include "core/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/util/assets.h"
#include "core/util/error.h"
#include "core/util/json_read.h"

namespace pac {
namespace {

using nlohmann::json;

Eigen::Vector3d Vec3(const json& j, const char* what) {
  if (!j.is_array() || j.size() != 3) throw UsageError(std::string(what) + " must be an array of 3 numbers");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

json Vec3Json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Isometry3d PoseFromJson(const json& j) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (j.contains("xyz")) X.translation() = Vec3(j["xyz"], "pose xyz");
  if (j.contains("rpy")) {
    const Eigen::Vector3d rpy = Vec3(j["rpy"], "pose rpy");
    X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return X;
}

json PoseToJson(const Eigen::Isometry3d& X) {
  // Roll-pitch-yaw from R = Rz(y) Ry(p) Rx(r).
  const Eigen::Matrix3d R = X.linear();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll = 0.0, yaw = 0.0;
  if (std::abs(std::cos(pitch)) > 1e-9) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {{"xyz", Vec3Json(X.translation())}, {"rpy", json::array({roll, pitch, yaw})}};
}

Shape ShapeFromJson(const json& j) {
  const ShapeType type = ParseShapeType(j.at("type").get<std::string>());
  switch (type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d s = Vec3(j.at("size"), "box size");
      return Shape::Box(s.x(), s.y(), s.z());
    }
    case ShapeType::kSphere: return Shape::Sphere(j.at("radius").get<double>());
    case ShapeType::kCylinder: return Shape::Cylinder(j.at("radius").get<double>(), j.at("length").get<double>());
    case ShapeType::kCapsule: return Shape::Capsule(j.at("radius").get<double>(), j.at("length").get<double>());
    case ShapeType::kPlane: return Shape::Plane();
    case ShapeType::kMesh:
    case ShapeType::kCompound:
      throw UsageError("mesh and compound shapes come from tasks and importers; scene files take primitives");
  }
  return Shape::Plane();
}

json ShapeToJson(const Shape& s) {
  json j{{"type", ShapeTypeName(s.type)}};
  switch (s.type) {
    case ShapeType::kBox: j["size"] = Vec3Json(s.size); break;
    case ShapeType::kSphere: j["radius"] = s.size.x(); break;
    case ShapeType::kCylinder:
    case ShapeType::kCapsule:
      j["radius"] = s.size.x();
      j["length"] = s.size.z();
      break;
    case ShapeType::kPlane: break;
    case ShapeType::kMesh:
      j["source"] = s.mesh_source;
      j["triangles"] = s.mesh ? s.mesh->num_triangles() : 0;
      break;
    case ShapeType::kCompound:
      j["pieces"] = s.children ? s.children->size() : 0;
      break;
  }
  return j;
}

// An integer field, `fallback` when absent: a JSON integer in [lo, hi]. A
// float would be cast to int (1e75, found by fuzz_scene, is undefined
// behaviour) and a larger integer would wrap: both refused (AsInteger).
int IntField(const json& j, const char* key, int fallback, int lo, int hi) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  const bool integer = v.is_number_integer();
  const long long n = integer ? AsInteger<long long>(v, key) : 0;
  if (!integer || n < lo || n > hi) {
    throw UsageError(std::string(key) + " = " + v.dump() + " is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(n);
}

Camera CameraFromJson(const json& j) {
  Camera c;
  c.width = IntField(j, "width", c.width, 1, 16384);
  c.height = IntField(j, "height", c.height, 1, 16384);
  c.fov_y_rad = j.value("fov_y_deg", 90.0) * std::numbers::pi / 180.0;
  c.near_m = j.value("near", c.near_m);
  c.far_m = j.value("far", c.far_m);
  if (j.contains("look_at")) {
    const auto& la = j["look_at"];
    c.X_WC = LookAt(Vec3(la.at("eye"), "look_at eye"), Vec3(la.at("target"), "look_at target"),
                    Vec3(la.value("up", json::array({0.0, 0.0, 1.0})), "look_at up"));
  } else if (j.contains("X_WC")) {
    c.X_WC = PoseFromJson(j["X_WC"]);
  }
  c.Validate();
  return c;
}

json CameraToJson(const Camera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fov_y_deg", c.fov_y_rad * 180.0 / std::numbers::pi},
          {"near", c.near_m}, {"far", c.far_m}, {"X_WC", PoseToJson(c.X_WC)}};
}

}  // namespace

int SceneDesc::BodyIndex(const std::string& body_name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == body_name) return static_cast<int>(i);
  }
  throw UsageError("scene '" + name + "' has no body called '" + body_name + "'");
}

const Camera& SceneDesc::GetCamera(const std::string& camera_name) const {
  auto it = cameras.find(camera_name);
  if (it == cameras.end()) {
    std::string known;
    for (const auto& [k, v] : cameras) known += (known.empty() ? "" : ", ") + k;
    throw UsageError("scene '" + name + "' has no camera '" + camera_name + "' (it has: " + known + ")");
  }
  return it->second;
}

void SceneDesc::Validate() const {
  if (!(world.time_step_s > 0.0 && world.time_step_s <= 0.1)) throw UsageError("time step must lie in (0, 0.1] s");
  if (world.solver_iterations < 1) throw UsageError("solver iterations must be at least 1");
  for (const auto& b : bodies) {
    if (b.mass_kg < 0.0) throw UsageError("body '" + b.name + "' has a negative mass");
    if (b.shape.type == ShapeType::kPlane && b.mass_kg > 0.0) throw UsageError("plane '" + b.name + "' must be static");
    if (b.shape.type != ShapeType::kPlane && b.shape.type != ShapeType::kMesh && b.shape.type != ShapeType::kCompound &&
        (b.shape.size.array() < 0).any()) {
      throw UsageError("body '" + b.name + "' has a negative size");
    }
  }
  for (const auto& [k, c] : cameras) c.Validate();
}

SceneDesc SceneFromJson(const json& j) {
  SceneDesc s;
  s.name = j.value("name", std::string("unnamed"));
  if (j.contains("world")) {
    const auto& w = j["world"];
    s.world.time_step_s = 1.0 / w.value("rate_hz", 1.0 / s.world.time_step_s);
    s.world.solver_iterations = IntField(w, "solver_iterations", s.world.solver_iterations, 1, 10000);
    s.world.solver_residual_threshold = w.value("solver_residual_threshold", s.world.solver_residual_threshold);
    s.world.gravity_mps2 = w.value("gravity", s.world.gravity_mps2);
    s.world.lateral_friction = w.value("lateral_friction", s.world.lateral_friction);
    s.world.spinning_friction = w.value("spinning_friction", s.world.spinning_friction);
    s.world.rolling_friction = w.value("rolling_friction", s.world.rolling_friction);
    s.world.restitution = w.value("restitution", s.world.restitution);
  }
  for (const auto& jb : j.value("bodies", json::array())) {
    BodyDesc b;
    b.name = jb.at("name").get<std::string>();
    try {
      b.shape = ShapeFromJson(jb.at("shape"));
      if (jb.contains("pose")) b.X_WB = PoseFromJson(jb["pose"]);
      b.mass_kg = jb.value("mass", 0.0);
      if (jb.contains("color")) b.color = Vec3(jb["color"], "color").cast<float>();
      if (jb.contains("lateral_friction")) b.lateral_friction = jb["lateral_friction"].get<double>();
      if (jb.contains("spinning_friction")) b.spinning_friction = jb["spinning_friction"].get<double>();
    } catch (const json::exception& e) {
      throw UsageError("body '" + b.name + "': " + e.what());
    }
    s.bodies.push_back(std::move(b));
  }
  const json cameras = j.value("cameras", json::object());
  for (const auto& [k, jc] : cameras.items()) {
    try {
      s.cameras[k] = CameraFromJson(jc);
    } catch (const json::exception& e) {
      throw UsageError("camera '" + k + "': " + e.what());
    } catch (const UsageError& e) {
      throw UsageError("camera '" + k + "': " + e.what());
    }
  }
  for (const auto& jr : j.value("robots", json::array())) {
    RobotDesc r;
    r.name = jr.value("name", std::string("robot"));
    try {
      std::filesystem::path urdf = jr.at("urdf").get<std::string>();
      if (urdf.is_relative()) urdf = AssetDir() / urdf;
      r.model = std::make_shared<RobotModel>(LoadUrdf(urdf));
      if (jr.contains("pose")) r.X_WB = PoseFromJson(jr["pose"]);
      r.fixed_base = jr.value("fixed_base", true);
      const json joints = jr.value("joints", json::object());
      for (const auto& [joint, q] : joints.items()) {
        r.model->JointIndex(joint);  // must exist
        r.initial_q[joint] = q.get<double>();
      }
    } catch (const json::exception& e) {
      throw UsageError("robot '" + r.name + "': " + e.what());
    } catch (const InputError& e) {  // its URDF's own error, which names the URDF: the scene is named too
      throw UsageError("robot '" + r.name + "': " + e.what());
    }
    s.robots.push_back(std::move(r));
  }
  s.grid_z_m = j.value("grid_z", 0.0);
  s.Validate();
  return s;
}

std::vector<VisualBody> SceneVisualBodies(const SceneDesc& scene) {
  std::vector<VisualBody> out;
  for (const auto& b : scene.bodies) {
    out.push_back({b.name, b.visuals.empty() ? std::vector<Visual>{Visual{b.shape, Eigen::Isometry3d::Identity(), b.color}}
                                             : b.visuals});
  }
  for (const auto& r : scene.robots) {
    for (const auto& l : r.model->links) out.push_back({r.name + "/" + l.name, l.visuals});
  }
  return out;
}

json SceneToJson(const SceneDesc& s) {
  json j{{"name", s.name}, {"grid_z", s.grid_z_m}};
  j["world"] = {{"rate_hz", 1.0 / s.world.time_step_s},
                {"solver_iterations", s.world.solver_iterations},
                {"solver_residual_threshold", s.world.solver_residual_threshold},
                {"gravity", s.world.gravity_mps2},
                {"lateral_friction", s.world.lateral_friction},
                {"spinning_friction", s.world.spinning_friction},
                {"rolling_friction", s.world.rolling_friction},
                {"restitution", s.world.restitution}};
  j["bodies"] = json::array();
  for (const auto& b : s.bodies) {
    json jb{{"name", b.name}, {"shape", ShapeToJson(b.shape)}, {"pose", PoseToJson(b.X_WB)},
            {"mass", b.mass_kg}, {"color", json::array({b.color.x(), b.color.y(), b.color.z()})}};
    if (b.lateral_friction) jb["lateral_friction"] = *b.lateral_friction;
    if (b.spinning_friction) jb["spinning_friction"] = *b.spinning_friction;
    j["bodies"].push_back(std::move(jb));
  }
  j["cameras"] = json::object();
  for (const auto& [k, c] : s.cameras) j["cameras"][k] = CameraToJson(c);
  j["robots"] = json::array();
  for (const auto& r : s.robots) {
    j["robots"].push_back({{"name", r.name}, {"urdf", r.model->source.string()}, {"pose", PoseToJson(r.X_WB)},
                           {"fixed_base", r.fixed_base}, {"joints", r.initial_q}});
  }
  return j;
}

std::vector<std::string> BuiltinSceneNames() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(AssetDir() / "scenes")) {
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

SceneDesc LoadScene(const std::string& name_or_path) {
  std::filesystem::path path(name_or_path);
  const bool is_file = path.extension() == ".json";
  if (!is_file) {
    path = AssetDir() / "scenes" / (name_or_path + ".json");
    if (!std::filesystem::exists(path)) {
      std::string known;
      for (const auto& n : BuiltinSceneNames()) known += (known.empty() ? "" : ", ") + n;
      throw UsageError("unknown scene '" + name_or_path + "' (known scenes: " + known + ", or a path to a .json file)");
    }
  } else if (!std::filesystem::exists(path)) {
    throw InputError("scene file " + path.string() + " does not exist");
  }
  json j;
  try {
    j = json::parse(ReadTextFile(path));
  } catch (const json::exception& e) {  // a syntax error, or a number beyond a double's range (out_of_range 406)
    throw InputError("scene file " + path.string() + " is not valid JSON: " + e.what());
  }
  try {
    return SceneFromJson(j);
  } catch (const UsageError& e) {
    throw InputError("scene file " + path.string() + ": " + e.what());
  } catch (const json::exception& e) {
    throw InputError("scene file " + path.string() + ": " + e.what());
  } catch (const std::filesystem::filesystem_error& e) {  // a path it names that the system refuses (fuzz_scene: a name too long)
    throw InputError("scene file " + path.string() + ": " + e.what());
  }
}

}  // namespace pac
