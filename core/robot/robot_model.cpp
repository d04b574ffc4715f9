#include "core/robot/robot_model.h"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <functional>
#include <map>

#include "core/scene/decompose.h"
#include "core/scene/mesh_io.h"
#include "core/util/assets.h"
#include "core/util/error.h"

namespace pac {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return X;
}

// Limits a URDF is checked against before urdfdom sees it.
constexpr std::size_t kMaxUrdfBytes = std::size_t{64} << 20;  // 64 MiB
constexpr int kMaxXmlDepth = 200;
constexpr std::size_t kMaxLinks = 10000;

// The deepest nesting of elements in `xml` (comments, declarations and
// processing instructions skipped). urdfdom's XML parser recurses once per
// level, so a file nested a million deep would overflow the stack.
int MaxElementDepth(const std::string& xml) {
  int depth = 0, deepest = 0;
  for (std::size_t i = xml.find('<'); i != std::string::npos; i = xml.find('<', i + 1)) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = xml.find("-->", i + 4);
      if (i == std::string::npos) break;
      continue;
    }
    const std::size_t close = xml.find('>', i + 1);
    if (close == std::string::npos) break;
    const char next = i + 1 < xml.size() ? xml[i + 1] : '\0';
    if (next == '/') {
      --depth;
    } else if (next != '!' && next != '?' && xml[close - 1] != '/') {
      deepest = std::max(deepest, ++depth);
    }
    i = close;
  }
  return deepest;
}

class UrdfReader {
 public:
  UrdfReader(std::filesystem::path urdf, std::vector<std::filesystem::path> search)
      : urdf_(std::move(urdf)), search_(std::move(search)) {}

  RobotModel Read() {
    std::error_code ec;
    const bool there = std::filesystem::exists(urdf_, ec);  // not the throwing form: a name too long is the file's problem
    if (ec) throw InputError("URDF file " + urdf_.string() + " cannot be read: " + ec.message());
    if (!there) throw InputError("URDF file " + urdf_.string() + " does not exist");
    if (std::filesystem::is_regular_file(urdf_, ec) && std::filesystem::file_size(urdf_, ec) > kMaxUrdfBytes) {
      throw InputError("URDF file " + urdf_.string() + " is larger than " + std::to_string(kMaxUrdfBytes >> 20) + " MiB");
    }
    const std::string xml = ReadTextFile(urdf_);
    if (const int depth = MaxElementDepth(xml); depth > kMaxXmlDepth) {
      throw InputError("URDF file " + urdf_.string() + " nests its elements " + std::to_string(depth) + " deep (at most " +
                       std::to_string(kMaxXmlDepth) + ")");
    }
    urdf::ModelInterfaceSharedPtr model;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw InputError("URDF file " + urdf_.string() + " is malformed: " + e.what());
    }
    if (!model || !model->getRoot()) {
      throw InputError("URDF file " + urdf_.string() +
                       " is malformed (not XML, no <robot>, a joint naming a missing link, or more than one root)");
    }
    if (model->links_.size() > kMaxLinks) {
      throw InputError("URDF file " + urdf_.string() + " has " + std::to_string(model->links_.size()) + " links (at most " +
                       std::to_string(kMaxLinks) + ")");
    }
    RobotModel out;
    out.name = model->getName();
    out.source = urdf_;
    materials_ = &model->materials_;
    // Depth-first from the root, so parents come before children.
    std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                           int parent_joint) {
      const int index = static_cast<int>(out.links.size());
      out.links.push_back(ReadLink(*link));
      out.links.back().parent_joint = parent_joint;
      if (parent_joint >= 0) out.joints[static_cast<std::size_t>(parent_joint)].child_link = index;
      for (const auto& child_joint : link->child_joints) {
        out.joints.push_back(ReadJoint(*child_joint, index));
        visit(model->getLink(child_joint->child_link_name), static_cast<int>(out.joints.size() - 1));
      }
    };
    visit(model->getRoot(), -1);
    // Mimics name joints by name: resolve them now that every joint has an index.
    for (std::size_t j = 0; j < out.joints.size(); ++j) {
      const auto src = model->getJoint(out.joints[j].name);
      if (src && src->mimic) {
        JointMimic m;
        m.joint = out.JointIndex(src->mimic->joint_name);
        m.multiplier = src->mimic->multiplier;
        m.offset = src->mimic->offset;
        out.joints[j].mimic = m;
      }
    }
    return out;
  }

 private:
  std::filesystem::path ResolveMesh(const std::string& filename) const {
    std::vector<std::filesystem::path> candidates;
    const std::string kPackage = "package://";
    const std::filesystem::path dir = urdf_.parent_path();
    if (filename.rfind(kPackage, 0) == 0) {
      const std::string rest = filename.substr(kPackage.size());
      const auto slash = rest.find('/');
      const std::string package = rest.substr(0, slash);
      const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
      for (const auto& s : search_) {
        candidates.push_back(s / package / inside);
        candidates.push_back(s / inside);
      }
      // The URDF usually lives inside its package: walk up looking for it.
      for (auto d = dir; !d.empty(); d = d.parent_path()) {
        if (d.filename() == package) candidates.push_back(d / inside);
        candidates.push_back(d / package / inside);
        if (d == d.parent_path()) break;
      }
      candidates.push_back(dir / inside);
    } else if (filename.rfind("file://", 0) == 0) {
      candidates.push_back(filename.substr(7));
    } else {
      const std::filesystem::path p(filename);
      if (p.is_absolute()) {
        candidates.push_back(p);
      } else {
        candidates.push_back(dir / p);
        for (const auto& s : search_) candidates.push_back(s / p);
      }
    }
    for (const auto& c : candidates) {
      if (std::filesystem::is_regular_file(c)) return c;
    }
    throw InputError("URDF file " + urdf_.string() + ": mesh '" + filename + "' not found (looked in " +
                     (candidates.empty() ? std::string("nothing") : candidates.front().parent_path().string()) +
                     (candidates.size() > 1 ? " and " + std::to_string(candidates.size() - 1) + " other places" : "") +
                     "; add folders with --search-path)");
  }

  // A link's collision shape: meshes become their hull or, where one hull
  // would fill their concavities, a compound of hulls (decompose.h).
  Shape ReadCollision(const urdf::GeometrySharedPtr& g, const std::string& link) {
    Shape s = ReadGeometry(g, link);
    if (s.type != ShapeType::kMesh) return s;
    auto it = collision_cache_.find(s.mesh.get());
    if (it == collision_cache_.end()) it = collision_cache_.emplace(s.mesh.get(), CollisionForMesh(s.mesh, s.mesh_source).shape).first;
    return it->second;
  }

  Shape ReadGeometry(const urdf::GeometrySharedPtr& g, const std::string& link) {
    if (!g) throw InputError("URDF file " + urdf_.string() + ": link '" + link + "' has a shape with no geometry");
    switch (g->type) {
      case urdf::Geometry::SPHERE: return Shape::Sphere(static_cast<const urdf::Sphere&>(*g).radius);
      case urdf::Geometry::BOX: {
        const auto& d = static_cast<const urdf::Box&>(*g).dim;
        return Shape::Box(d.x, d.y, d.z);
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*g);
        return Shape::Cylinder(c.radius, c.length);
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*g);
        const auto path = ResolveMesh(m.filename);
        const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
        const std::string key = path.string() + "|" + std::to_string(scale.x()) + "," + std::to_string(scale.y()) +
                                "," + std::to_string(scale.z());
        auto it = mesh_cache_.find(key);
        if (it == mesh_cache_.end()) {
          try {
            it = mesh_cache_.emplace(key, LoadMesh(path, scale)).first;
          } catch (const Error& e) {
            throw InputError("URDF file " + urdf_.string() + ", link '" + link + "': " + e.what());
          }
        }
        return Shape::Mesh(it->second, path.string());
      }
    }
    throw InputError("URDF file " + urdf_.string() + ": link '" + link + "' has an unknown geometry type");
  }

  LinkDesc ReadLink(const urdf::Link& link) {
    LinkDesc out;
    out.name = link.name;
    if (link.inertial) {
      const auto& in = *link.inertial;
      out.mass_kg = in.mass;
      out.X_LI = ToIsometry(in.origin);
      out.inertia_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    }
    for (const auto& v : link.visual_array) {
      Visual lv;
      lv.shape = ReadGeometry(v->geometry, link.name);
      lv.X_BV = ToIsometry(v->origin);
      urdf::MaterialSharedPtr mat = v->material;
      if ((!mat || mat->color.a == 0) && !v->material_name.empty() && materials_->count(v->material_name)) {
        mat = materials_->at(v->material_name);
      }
      if (mat) {
        lv.color = Eigen::Vector3f(mat->color.r, mat->color.g, mat->color.b);
      } else if (lv.shape.type == ShapeType::kMesh) {
        MeshFileColor(lv.shape.mesh_source, lv.color);
      }
      out.visuals.push_back(std::move(lv));
    }
    for (const auto& c : link.collision_array) {
      LinkCollision lc;
      lc.shape = ReadCollision(c->geometry, link.name);
      lc.X_LC = ToIsometry(c->origin);
      out.collisions.push_back(std::move(lc));
    }
    return out;
  }

  JointDesc ReadJoint(const urdf::Joint& j, int parent_link) {
    JointDesc out;
    out.name = j.name;
    out.parent_link = parent_link;
    out.X_PJ = ToIsometry(j.parent_to_joint_origin_transform);
    switch (j.type) {
      case urdf::Joint::FIXED: out.type = JointType::kFixed; break;
      case urdf::Joint::REVOLUTE: out.type = JointType::kRevolute; break;
      case urdf::Joint::CONTINUOUS: out.type = JointType::kContinuous; break;
      case urdf::Joint::PRISMATIC: out.type = JointType::kPrismatic; break;
      default:
        throw InputError("URDF file " + urdf_.string() + ": joint '" + j.name +
                         "' is floating, planar or unknown (supported: fixed, revolute, continuous, prismatic)");
    }
    Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (out.movable()) {
      if (axis.norm() < 1e-9) throw InputError("URDF file " + urdf_.string() + ": joint '" + j.name + "' has a zero axis");
      out.axis_J = axis.normalized();
    }
    if (j.limits) {
      out.lower = j.limits->lower;
      out.upper = j.limits->upper;
      out.velocity_limit = j.limits->velocity;
      out.effort_limit = j.limits->effort;
    } else if (out.limited()) {
      throw InputError("URDF file " + urdf_.string() + ": " + JointTypeName(out.type) + " joint '" + j.name +
                       "' has no <limit>");
    }
    if (out.limited() && out.lower > out.upper) {
      throw InputError("URDF file " + urdf_.string() + ": joint '" + j.name + "' has lower limit above upper");
    }
    if (j.dynamics) {
      out.damping = j.dynamics->damping;
      out.friction = j.dynamics->friction;
    }
    return out;
  }

  std::filesystem::path urdf_;
  std::vector<std::filesystem::path> search_;
  const std::map<std::string, urdf::MaterialSharedPtr>* materials_ = nullptr;
  std::map<std::string, std::shared_ptr<TriangleMesh>> mesh_cache_;
  std::map<const TriangleMesh*, Shape> collision_cache_;  // keyed by the meshes in mesh_cache_
};

}  // namespace

int RobotModel::LinkIndex(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  throw UsageError("robot '" + name + "' has no link '" + link_name + "'");
}

int RobotModel::JointIndex(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  throw UsageError("robot '" + name + "' has no joint '" + joint_name + "'");
}

double RobotModel::TotalMass() const {
  double m = 0.0;
  for (const auto& l : links) m += l.mass_kg;
  return m;
}

std::vector<int> RobotModel::ActuatedJoints() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].movable() && !joints[i].mimic) out.push_back(static_cast<int>(i));
  }
  return out;
}

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

RobotModel LoadUrdf(const std::filesystem::path& urdf, const std::vector<std::filesystem::path>& search_paths) {
  return UrdfReader(urdf, search_paths).Read();
}

}  // namespace pac
