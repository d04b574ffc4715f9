#include "core/tasks/nav_task.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <queue>

#include "core/scene/decompose.h"
#include "core/scene/mesh_io.h"
#include "core/sim/world.h"
#include "core/util/assets.h"
#include "core/util/error.h"
#include "core/util/rng.h"

namespace pac {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kCameraSize = 200;
constexpr double kCameraHeight_m = 1.0;
constexpr double kCameraForward_m = 0.15;
constexpr double kCameraPitch_rad = 15.0 * kPi / 180.0;  // looking down
constexpr double kCameraFov_rad = 60.0 * kPi / 180.0;
constexpr double kSweepStep_m = 0.01, kSweepTurn_rad = 0.02;
constexpr double kPlanMargin_m = 0.08;  // beyond the robot's radius, on the expert's map
// The expert keeps its distance where the room allows: within kClearance_m of
// the margin's edge a grid step costs up to 1 + kClearanceWeight times its
// length, so a route runs down the middle of a gap and stays off the furniture
// in the open, as a person driving would (a shortest path skims the margin).
constexpr double kClearance_m = 0.4;
constexpr double kClearanceWeight = 4.0;
constexpr double kLookahead_m = 0.4;
constexpr double kTurnThreshold_rad = 0.12;

double Wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

std::array<double, 2> Range(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 2) throw UsageError(what + " must be [lo, hi]");
  const double lo = j[0].get<double>(), hi = j[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi)) throw UsageError(what + " must be finite");
  if (!(lo < hi)) throw UsageError(what + " must have lo < hi");
  return {lo, hi};
}

Eigen::Isometry3d Planar(double x, double y, double yaw, double z = 0.0) {
  return Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
}

// ---- Furniture ------------------------------------------------------------

// A box piece at (x, y) of the furniture frame, from z0 to z1.
CompoundChild Piece(double sx, double sy, double z0, double z1, double x, double y) {
  return {Shape::Box(sx, sy, z1 - z0), Eigen::Isometry3d(Eigen::Translation3d(x, y, 0.5 * (z0 + z1)))};
}

Eigen::Vector3f Wood(Rng& rng) {
  const double t = rng.Uniform();
  return Eigen::Vector3f(static_cast<float>(0.35 + 0.35 * t), static_cast<float>(0.22 + 0.25 * t),
                         static_cast<float>(0.12 + 0.15 * t));
}

nlohmann::json SampleTable(Rng& rng) {
  const Eigen::Vector3f c = Wood(rng);
  return {{"kind", "table"},       {"length_m", rng.Uniform(0.8, 1.6)},  {"width_m", rng.Uniform(0.6, 1.0)},
          {"height_m", rng.Uniform(0.70, 0.78)}, {"leg_m", rng.Uniform(0.04, 0.07)}, {"color", {c.x(), c.y(), c.z()}}};
}

nlohmann::json SampleChair(Rng& rng) {
  const Eigen::Vector3f c = Wood(rng);
  return {{"kind", "chair"},        {"seat_m", rng.Uniform(0.40, 0.50)},     {"seat_height_m", rng.Uniform(0.42, 0.48)},
          {"leg_m", rng.Uniform(0.03, 0.04)}, {"back_height_m", rng.Uniform(0.35, 0.50)}, {"color", {c.x(), c.y(), c.z()}}};
}

// Procedural furniture in its own frame (footprint centred on the origin, on the floor).
std::vector<CompoundChild> FurniturePieces(const nlohmann::json& f) {
  std::vector<CompoundChild> pieces;
  const std::string kind = f.at("kind").get<std::string>();
  if (kind == "table") {
    const double L = f.at("length_m"), W = f.at("width_m"), H = f.at("height_m"), l = f.at("leg_m"), top = 0.04;
    pieces.push_back(Piece(L, W, H - top, H, 0, 0));
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) pieces.push_back(Piece(l, l, 0, H - top, sx * (0.5 * L - 0.05 - 0.5 * l), sy * (0.5 * W - 0.05 - 0.5 * l)));
    }
  } else if (kind == "chair") {
    const double S = f.at("seat_m"), H = f.at("seat_height_m"), l = f.at("leg_m"), B = f.at("back_height_m"), t = 0.04;
    pieces.push_back(Piece(S, S, H - t, H, 0, 0));
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) pieces.push_back(Piece(l, l, 0, H - t, sx * (0.5 * S - 0.5 * l), sy * (0.5 * S - 0.5 * l)));
    }
    pieces.push_back(Piece(0.03, S, H, H + B, -0.5 * S + 0.015, 0));  // the back, on the chair's -x side
  } else {
    throw UsageError("furniture kind '" + kind + "' (table, chair)");
  }
  return pieces;
}

// A furniture mesh file standing on the floor, centred on its footprint.
struct ImportedFurniture {
  std::shared_ptr<TriangleMesh> mesh;
  Shape collision;
};

ImportedFurniture ImportFurniture(const std::string& file, double scale) {
  static std::mutex mu;
  static std::map<std::pair<std::string, double>, ImportedFurniture> cache;  // guarded by mu
  std::unique_lock lock(mu);
  auto it = cache.find({file, scale});
  if (it != cache.end()) return it->second;
  auto mesh = std::make_shared<TriangleMesh>(*LoadMesh(file, Eigen::Vector3d::Constant(scale)));
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& v : mesh->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3f shift(-0.5f * (lo.x() + hi.x()), -0.5f * (lo.y() + hi.y()), -lo.z());
  for (auto& v : mesh->vertices) v += shift;
  if ((hi - lo).maxCoeff() > 4.0f) {
    throw InputError("furniture " + file + " is " + std::to_string((hi - lo).maxCoeff()) +
                     " m across: check --object-scale (0.001 for millimetres)");
  }
  ImportedFurniture f{mesh, CollisionForMesh(mesh, file).shape};
  return cache.emplace(std::make_pair(file, scale), f).first->second;
}

// ---- Footprints and the grid ------------------------------------------------

using Polygon = std::vector<Eigen::Vector2d>;  // convex, counter-clockwise

Polygon ConvexHull2(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  Polygon h(2 * p.size());
  std::size_t k = 0;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The footprints of the parts of `s` (posed at X) between z = 0 and `height`.
void Footprints(const Shape& s, const Eigen::Isometry3d& X, double height, std::vector<Polygon>& out) {
  if (s.type == ShapeType::kCompound) {
    for (const auto& c : *s.children) Footprints(c.shape, X * c.X_BC, height, out);
    return;
  }
  if (s.type == ShapeType::kPlane) return;
  std::vector<Eigen::Vector3d> points;
  if (s.type == ShapeType::kMesh) {
    for (const auto& v : s.mesh->vertices) points.push_back(X * v.cast<double>());
  } else {
    const TriangleMesh m = Tessellate(s);
    for (const auto& v : m.vertices) points.push_back(X * v.cast<double>());
  }
  double zmin = 1e9, zmax = -1e9;
  for (const auto& p : points) zmin = std::min(zmin, p.z()), zmax = std::max(zmax, p.z());
  if (zmax < 0.0 || zmin > height) return;
  std::vector<Eigen::Vector2d> flat;
  for (const auto& p : points) flat.push_back(p.head<2>());
  out.push_back(ConvexHull2(std::move(flat)));
}

double DistanceOutside(const Polygon& poly, const Eigen::Vector2d& p) {
  bool inside = poly.size() >= 3;
  double best = 1e9;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d d = b - a;
    if (d.x() * (p - a).y() - d.y() * (p - a).x() < 0) inside = false;
    const double t = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (a + t * d - p).norm());
  }
  return inside ? 0.0 : best;
}

// Each cell's distance (m) to the nearest occupied cell of g, up to `cap`
// (8-connected chamfer distance, a multi-source Dijkstra).
std::vector<double> ClearanceField(const OccupancyGrid& g, double cap) {
  std::vector<double> d(g.cells.size(), cap);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    if (g.cells[c] != 0) d[c] = 0.0, open.push({0.0, c});
  }
  while (!open.empty()) {
    const auto [dc, c] = open.top();
    open.pop();
    if (dc > d[c]) continue;
    const int x = static_cast<int>(c) % g.nx, y = static_cast<int>(c) / g.nx;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || x + dx < 0 || y + dy < 0 || x + dx >= g.nx || y + dy >= g.ny) continue;
        const std::size_t n = static_cast<std::size_t>((y + dy) * g.nx + x + dx);
        const double nd = dc + g.resolution * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        if (nd < d[n]) d[n] = nd, open.push({nd, n});
      }
    }
  }
  return d;
}

// A* on the grid (8-connected) from a to b; cells in `blocked` are walls too.
// A step into a cell near the occupied ones costs more (`clearance`, g's
// ClearanceField up to kClearance_m); the heuristic, the plain octile
// distance, stays admissible.
std::vector<Eigen::Vector2d> PlanPath(const OccupancyGrid& g, const std::vector<double>& clearance,
                                      const std::vector<std::uint8_t>& blocked, Eigen::Vector2d a, Eigen::Vector2d b) {
  const int sx = g.Ix(a.x()), sy = g.Iy(a.y()), tx = g.Ix(b.x()), ty = g.Iy(b.y());
  const auto free = [&](int x, int y) { return !g.Occupied(x, y) && blocked[static_cast<std::size_t>(y * g.nx + x)] == 0; };
  if (!free(tx, ty)) return {};
  const auto id = [&](int x, int y) { return static_cast<std::size_t>(y * g.nx + x); };
  std::vector<double> cost(g.cells.size(), 1e18);
  std::vector<int> from(g.cells.size(), -1);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const auto h = [&](int x, int y) {
    const double dx = std::abs(x - tx), dy = std::abs(y - ty);
    return std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy);
  };
  cost[id(sx, sy)] = 0.0;
  open.push({h(sx, sy), id(sx, sy)});
  while (!open.empty()) {
    const auto [f, c] = open.top();
    open.pop();
    const int x = static_cast<int>(c) % g.nx, y = static_cast<int>(c) / g.nx;
    if (x == tx && y == ty) break;
    if (f > cost[c] + h(x, y) + 1e-9) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !free(x + dx, y + dy)) continue;
        // No corner cutting: a diagonal needs both side cells free.
        if (dx != 0 && dy != 0 && (!free(x + dx, y) || !free(x, y + dy))) continue;
        const std::size_t n = id(x + dx, y + dy);
        const double near = 1.0 - clearance[n] / kClearance_m;
        const double nc = cost[c] + ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0) * (1.0 + kClearanceWeight * near);
        if (nc < cost[n]) {
          cost[n] = nc;
          from[n] = static_cast<int>(c);
          open.push({nc + h(x + dx, y + dy), n});
        }
      }
    }
  }
  if (from[id(tx, ty)] < 0) return {};
  std::vector<Eigen::Vector2d> path;
  for (int c = static_cast<int>(id(tx, ty)); c >= 0; c = from[static_cast<std::size_t>(c)]) {
    path.push_back(g.Centre(c % g.nx, c / g.nx));
    if (c == static_cast<int>(id(sx, sy))) break;
  }
  std::reverse(path.begin(), path.end());
  path.back() = b;
  return path;
}

}  // namespace

Eigen::VectorXd NavAction(NavPrimitive p) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(4);
  a[static_cast<int>(p)] = 1.0;
  return a;
}

const char* NavPrimitiveName(NavPrimitive p) {
  switch (p) {
    case NavPrimitive::kForward: return "forward";
    case NavPrimitive::kBackward: return "backward";
    case NavPrimitive::kLeft: return "left";
    case NavPrimitive::kRight: return "right";
  }
  return "?";
}

NavRoom NavRoom::Load(const std::filesystem::path& file) {
  NavRoom r;
  r.file = file.string();
  std::ifstream in(file);
  if (!in) throw InputError("nav room " + file.string() + " cannot be read");
  try {
    const auto j = nlohmann::json::parse(in);
    r.scene = SceneFromJson(j);
    const auto& n = j.at("nav");
    const auto& s = n.at("start");
    r.start = {s.at("x").get<double>(), s.at("y").get<double>(), s.at("yaw").get<double>()};
    const auto tx = Range(n.at("target_region").at("x"), "target_region x"), ty = Range(n.at("target_region").at("y"), "target_region y");
    r.target = {tx[0], tx[1], ty[0], ty[1]};
    const auto& fr = n.at("furniture_range");
    const auto fx = Range(fr.at("x"), "furniture_range x"), fy = Range(fr.at("y"), "furniture_range y"),
               fyaw = Range(fr.at("yaw"), "furniture_range yaw");
    r.furniture_range = {fx[0], fx[1], fy[0], fy[1], fyaw[0], fyaw[1]};
    const auto rx = Range(n.at("room").at("x"), "room x"), ry = Range(n.at("room").at("y"), "room y");
    r.room = {rx[0], rx[1], ry[0], ry[1]};
    r.robot_radius = n.value("robot_radius", r.robot_radius);
    r.robot_height = n.value("robot_height", r.robot_height);
    r.max_steps = n.value("max_steps", r.max_steps);
    // Sizes that the planner's grid and the episodes are made from: a room of
    // 10^6 m would ask for 10^15 cells.
    if (!Eigen::Vector3d(r.start.x, r.start.y, r.start.yaw).allFinite()) throw UsageError("the start must be finite");
    if (r.room[1] - r.room[0] > 100.0 || r.room[3] - r.room[2] > 100.0) throw UsageError("the room is larger than 100 m x 100 m");
    // The furniture is placed at a centre drawn from this range: inside the
    // room, or the planner's grid would not hold it.
    if (r.furniture_range[0] < r.room[0] || r.furniture_range[1] > r.room[1] || r.furniture_range[2] < r.room[2] ||
        r.furniture_range[3] > r.room[3]) {
      throw UsageError("furniture_range's x and y must lie inside the room's");
    }
    if (!(r.robot_radius > 0.0 && r.robot_radius <= 5.0)) throw UsageError("robot_radius must lie in (0, 5] m");
    if (!(r.robot_height > 0.0 && r.robot_height <= 10.0)) throw UsageError("robot_height must lie in (0, 10] m");
    if (r.max_steps < 1 || r.max_steps > 100000) throw UsageError("max_steps must lie in [1, 100000]");
  } catch (const nlohmann::json::exception& e) {
    throw InputError("nav room " + file.string() + ": " + e.what());
  } catch (const UsageError& e) {
    throw InputError("nav room " + file.string() + ": " + e.what());
  }
  // The start must be free: inside the room, clear of every body.
  const Eigen::Vector2d st(r.start.x, r.start.y);
  if (st.x() - r.robot_radius < r.room[0] || st.x() + r.robot_radius > r.room[1] || st.y() - r.robot_radius < r.room[2] ||
      st.y() + r.robot_radius > r.room[3]) {
    throw InputError("nav room " + file.string() + ": the start (" + std::to_string(st.x()) + ", " +
                     std::to_string(st.y()) + ") is not inside the room with the robot's radius");
  }
  // A start inside a body is named first; then one that the robot's disc overlaps.
  for (const bool centre : {true, false}) {
    for (const auto& b : r.scene.bodies) {
      std::vector<Polygon> fp;
      Footprints(b.shape, b.X_WB, r.robot_height, fp);
      for (const auto& p : fp) {
        const double d = DistanceOutside(p, st);
        if (centre ? d == 0.0 : d < r.robot_radius) {
          throw InputError("nav room " + file.string() + ": the start (" + std::to_string(st.x()) + ", " +
                           std::to_string(st.y()) + ") is " + (centre ? "inside" : "within the robot's radius of") +
                           " body '" + b.name + "'");
        }
      }
    }
  }
  return r;
}

// ---- The environment --------------------------------------------------------

NavEnvironment::NavEnvironment(const NavRoom& room, EnvSpec spec, Renderer* renderer)
    : room_(room), spec_(std::move(spec)), renderer_(renderer) {
  scene_ = room_.scene;
  scene_.name = "nav";
  scene_.grid_z_m = 0.0;
  obstacle_.assign(scene_.bodies.size(), true);
  obstacle_[static_cast<std::size_t>(scene_.BodyIndex("floor"))] = false;
  // The target region on the floor: drawn, not an obstacle.
  BodyDesc region;
  region.name = "target_region";
  region.shape = Shape::Box(room_.target[1] - room_.target[0], room_.target[3] - room_.target[2], 0.004);
  region.X_WB = Planar(0.5 * (room_.target[0] + room_.target[1]), 0.5 * (room_.target[2] + room_.target[3]), 0.0, 0.002);
  region.color = Eigen::Vector3f(0.90f, 0.55f, 0.50f);
  scene_.bodies.push_back(region);
  obstacle_.push_back(false);
  // The furniture.
  for (const char* slot : {"table", "chair"}) {
    const auto& f = spec_.params.at(slot);
    const auto& pose = f.at("pose");
    BodyDesc b;
    b.name = slot;
    b.X_WB = Planar(pose.at(0).get<double>(), pose.at(1).get<double>(), pose.at(2).get<double>());
    if (f.contains("file")) {
      const ImportedFurniture imp = ImportFurniture(f.at("file").get<std::string>(), f.at("scale").get<double>());
      b.shape = Shape::Mesh(imp.mesh, f.at("file").get<std::string>());  // static: its exact triangles collide
      map_shapes_[scene_.bodies.size()] = imp.collision;                  // its convex pieces on the map
      b.visuals.push_back({Shape::Mesh(imp.mesh), Eigen::Isometry3d::Identity(), Eigen::Vector3f(0.55f, 0.42f, 0.30f)});
    } else {
      const auto pieces = FurniturePieces(f);
      const auto& c = f.at("color");
      const Eigen::Vector3f color(c.at(0).get<float>(), c.at(1).get<float>(), c.at(2).get<float>());
      for (const auto& p : pieces) b.visuals.push_back({p.shape, p.X_BC, color});
      b.shape = Shape::Compound(pieces);
    }
    scene_.bodies.push_back(b);
    obstacle_.push_back(true);
  }
  // The robot: a round base, a mast and a head with the camera; it collides as one cylinder.
  BodyDesc robot;
  robot.name = "robot";
  robot.kinematic = true;
  const double r = room_.robot_radius, h = room_.robot_height;
  robot.shape = Shape::Compound({{Shape::Cylinder(r, h - 0.02), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.02 + 0.5 * (h - 0.02)))}});
  robot.visuals = {{Shape::Cylinder(r, 0.34), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.19)), Eigen::Vector3f(0.85f, 0.85f, 0.87f)},
                   {Shape::Cylinder(0.09, 0.66), Eigen::Isometry3d(Eigen::Translation3d(-0.05, 0, 0.69)), Eigen::Vector3f(0.3f, 0.3f, 0.32f)},
                   {Shape::Box(0.16, 0.26, 0.12), Eigen::Isometry3d(Eigen::Translation3d(0.05, 0, kCameraHeight_m)), Eigen::Vector3f(0.2f, 0.2f, 0.22f)},
                   {Shape::Box(0.04, 0.12, 0.04), Eigen::Isometry3d(Eigen::Translation3d(0.14, 0, kCameraHeight_m)), Eigen::Vector3f(0.1f, 0.3f, 0.6f)}};
  robot.X_WB = Planar(room_.start.x, room_.start.y, room_.start.yaw);
  scene_.bodies.push_back(robot);
  obstacle_.push_back(false);
  robot_body_ = static_cast<int>(scene_.bodies.size()) - 1;
  Camera cam;
  cam.width = cam.height = kCameraSize;
  cam.fov_y_rad = kCameraFov_rad;
  cam.near_m = 0.05;
  cam.far_m = 10.0;
  scene_.cameras[kTaskCamera] = cam;
  world_ = std::make_unique<World>(scene_);
  if (renderer_ != nullptr) bodies_ = renderer_->AddScene(scene_);
  Reset();
}

NavEnvironment::~NavEnvironment() {
  if (renderer_ != nullptr) renderer_->RemoveBodies(bodies_);
}

void NavEnvironment::Reset() {
  SetPose(room_.start);
  steps_ = 0;
  done_ = success_ = collided_ = false;
  collision_with_.clear();
}

void NavEnvironment::SetPose(const Pose2& pose) {
  pose_ = pose;
  world_->SetBodyPose(robot_body_, Planar(pose.x, pose.y, pose.yaw));
  scene_.cameras[kTaskCamera].X_WC = FrontCamera().X_WC;
  trajectory_ = {pose};
}

Camera NavEnvironment::FrontCamera() const {
  Camera c = scene_.cameras.at(kTaskCamera);
  const Eigen::Vector3d fwd(std::cos(pose_.yaw), std::sin(pose_.yaw), 0.0);
  const Eigen::Vector3d eye = Eigen::Vector3d(pose_.x, pose_.y, kCameraHeight_m) + kCameraForward_m * fwd;
  const Eigen::Vector3d look = std::cos(kCameraPitch_rad) * fwd - std::sin(kCameraPitch_rad) * Eigen::Vector3d::UnitZ();
  c.X_WC = LookAt(eye, eye + look, Eigen::Vector3d::UnitZ());
  return c;
}

RenderOptions NavEnvironment::ObservationRenderOptions() const {
  RenderOptions o;
  o.hidden.assign(scene_.bodies.size(), false);
  o.hidden[static_cast<std::size_t>(robot_body_)] = true;
  return o;
}

void NavEnvironment::RenderObservation(CameraImages& out) {
  if (renderer_ == nullptr) throw std::logic_error("nav: observations need a renderer");
  world_->VisualPoses(poses_);
  const Camera cam = FrontCamera();
  renderer_->Render(bodies_, cam, poses_, ObservationRenderOptions(), target_);
  target_.ReadRgb(out.rgb);
  target_.ReadDepth(cam.near_m, cam.far_m, out.depth);
  target_.ReadMask(out.mask);
}

const Observation& NavEnvironment::Observe() {
  if (renderer_ == nullptr) throw std::logic_error("nav: observations need a renderer");
  world_->VisualPoses(poses_);
  const Camera cam = FrontCamera();
  RenderOptions options = ObservationRenderOptions();
  options.write_ids = false;  // the observation is colour and depth
  renderer_->Render(bodies_, cam, poses_, options, target_);
  target_.ReadRgb(observation_.rgb);
  target_.ReadDepth(cam.near_m, cam.far_m, observation_.depth);
  observation_.state = Eigen::Vector3d(pose_.x, pose_.y, pose_.yaw);
  return observation_;
}

Pose2 NavEnvironment::Apply(const Pose2& p, NavPrimitive m) const {
  Pose2 q = p;
  switch (m) {
    case NavPrimitive::kForward: q.x += kNavStep_m * std::cos(p.yaw), q.y += kNavStep_m * std::sin(p.yaw); break;
    case NavPrimitive::kBackward: q.x -= kNavStep_m * std::cos(p.yaw), q.y -= kNavStep_m * std::sin(p.yaw); break;
    case NavPrimitive::kLeft: q.yaw = Wrap(p.yaw + kNavTurn_rad); break;
    case NavPrimitive::kRight: q.yaw = Wrap(p.yaw - kNavTurn_rad); break;
  }
  return q;
}

bool NavEnvironment::Collides(const Pose2& p, std::string* with) {
  world_->SetBodyPose(robot_body_, Planar(p.x, p.y, p.yaw));
  for (const int b : world_->Penetrations(robot_body_)) {
    if (!obstacle_[static_cast<std::size_t>(b)]) continue;
    if (with != nullptr) *with = scene_.bodies[static_cast<std::size_t>(b)].name;
    return true;
  }
  return false;
}

bool NavEnvironment::MoveCollides(NavPrimitive m, std::string* with) {
  const Pose2 to = Apply(pose_, m);
  const double dist = std::hypot(to.x - pose_.x, to.y - pose_.y), turn = std::abs(Wrap(to.yaw - pose_.yaw));
  const int n = std::max(1, static_cast<int>(std::ceil(std::max(dist / kSweepStep_m, turn / kSweepTurn_rad))));
  bool hit = false;
  for (int k = 1; k <= n && !hit; ++k) {
    const double s = static_cast<double>(k) / n;
    hit = Collides({pose_.x + s * (to.x - pose_.x), pose_.y + s * (to.y - pose_.y), Wrap(pose_.yaw + s * Wrap(to.yaw - pose_.yaw))}, with);
  }
  world_->SetBodyPose(robot_body_, Planar(pose_.x, pose_.y, pose_.yaw));
  return hit;
}

void NavEnvironment::Act(const Eigen::VectorXd& action) {
  if (action.size() != 4) throw UsageError("nav actions are 4 scores (forward, backward, left, right)");
  if (done_) return;
  Eigen::Index best = 0;
  action.maxCoeff(&best);
  const auto m = static_cast<NavPrimitive>(best);
  ++steps_;
  collision_with_.clear();
  if (MoveCollides(m, &collision_with_)) {
    collided_ = true;  // the move is not made; the episode ends as a failure
    done_ = true;
  } else {
    pose_ = Apply(pose_, m);
    world_->SetBodyPose(robot_body_, Planar(pose_.x, pose_.y, pose_.yaw));
    trajectory_.push_back(pose_);
    success_ = room_.InTarget(pose_.x, pose_.y);
    done_ = success_ || steps_ >= room_.max_steps;
  }
  NotifyStep();
}

Eigen::VectorXd NavEnvironment::TwistAction(const Twist& twist) const {
  // A turn at 1 rad/s weighs as much as 0.25 m/s forward; below 2 cm/s (0.08 rad/s) nothing.
  const double forward = twist.linear.x(), turn = 0.25 * twist.angular.z();
  if (std::max(std::abs(forward), std::abs(turn)) < 0.02) return {};
  if (std::abs(forward) >= std::abs(turn)) return NavAction(forward > 0 ? NavPrimitive::kForward : NavPrimitive::kBackward);
  return NavAction(turn > 0 ? NavPrimitive::kLeft : NavPrimitive::kRight);
}

Eigen::Isometry3d NavEnvironment::EndEffectorPose() const { return world_->BodyPose(robot_body_); }

OccupancyGrid NavEnvironment::Map(double inflation_m, double resolution_m) const {
  OccupancyGrid g;
  g.x0 = room_.room[0] - 0.1;
  g.y0 = room_.room[2] - 0.1;
  g.resolution = resolution_m;
  g.nx = static_cast<int>(std::ceil((room_.room[1] - room_.room[0] + 0.2) / resolution_m));
  g.ny = static_cast<int>(std::ceil((room_.room[3] - room_.room[2] + 0.2) / resolution_m));
  g.cells.assign(static_cast<std::size_t>(g.nx * g.ny), 0);
  std::vector<Polygon> polys;
  for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
    if (!obstacle_[b]) continue;
    const BodyDesc& body = scene_.bodies[b];
    if (const auto it = map_shapes_.find(b); it != map_shapes_.end()) {
      Footprints(it->second, body.X_WB, room_.robot_height, polys);  // imported furniture: its convex pieces
    } else {
      Footprints(body.shape, body.X_WB, room_.robot_height, polys);
    }
  }
  for (const auto& p : polys) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
    for (const auto& v : p) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const int x0 = std::max(0, g.Ix(lo.x() - inflation_m)), x1 = std::min(g.nx - 1, g.Ix(hi.x() + inflation_m));
    const int y0 = std::max(0, g.Iy(lo.y() - inflation_m)), y1 = std::min(g.ny - 1, g.Iy(hi.y() + inflation_m));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        if (DistanceOutside(p, g.Centre(ix, iy)) <= inflation_m) g.cells[static_cast<std::size_t>(iy * g.nx + ix)] = 1;
      }
    }
  }
  // Outside the room's walls is occupied too.
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const Eigen::Vector2d c = g.Centre(ix, iy);
      if (c.x() < room_.room[0] + inflation_m || c.x() > room_.room[1] - inflation_m || c.y() < room_.room[2] + inflation_m ||
          c.y() > room_.room[3] - inflation_m) {
        g.cells[static_cast<std::size_t>(iy * g.nx + ix)] = 1;
      }
    }
  }
  return g;
}

namespace {
constexpr double kMapPxPerM = 50.0;

void Dot(RgbImage& img, double px, double py, double r, const Eigen::Vector3i& c) {
  for (int v = std::max(0, static_cast<int>(py - r)); v <= std::min(img.height - 1, static_cast<int>(py + r)); ++v) {
    for (int u = std::max(0, static_cast<int>(px - r)); u <= std::min(img.width - 1, static_cast<int>(px + r)); ++u) {
      if ((u - px) * (u - px) + (v - py) * (v - py) <= r * r) {
        for (int k = 0; k < 3; ++k) img.at(u, v, k) = static_cast<std::uint8_t>(c[k]);
      }
    }
  }
}
}  // namespace

bool NavEnvironment::DrawMap(RgbImage& out) const {
  const double res = 1.0 / kMapPxPerM;
  if (!map_obstacles_) {
    map_obstacles_ = std::make_unique<OccupancyGrid>(Map(0.0, res));
    map_margin_ = std::make_unique<OccupancyGrid>(Map(room_.robot_radius + kPlanMargin_m, res));
  }
  const OccupancyGrid& g = *map_obstacles_;
  out.Resize(g.nx, g.ny);
  // Image row 0 is the room's +y edge, column 0 its -x edge: x right, y up.
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const Eigen::Vector2d c = g.Centre(ix, iy);
      Eigen::Vector3i col(235, 232, 224);
      if (room_.InTarget(c.x(), c.y())) col = Eigen::Vector3i(240, 170, 160);
      if (map_margin_->Occupied(ix, iy)) col = Eigen::Vector3i(200, 198, 192);
      if (g.Occupied(ix, iy)) col = Eigen::Vector3i(70, 62, 56);
      for (int k = 0; k < 3; ++k) out.at(ix, g.ny - 1 - iy, k) = static_cast<std::uint8_t>(col[k]);
    }
  }
  // The expert's two routes, once planned: left green, right orange.
  if (planned_) {
    DrawPath(out, routes_[0], Eigen::Vector3i(40, 160, 70));
    DrawPath(out, routes_[1], Eigen::Vector3i(220, 130, 20));
  }
  std::vector<Eigen::Vector2d> driven;
  for (const auto& p : trajectory_) driven.emplace_back(p.x, p.y);
  DrawPath(out, driven, Eigen::Vector3i(30, 90, 200));
  const auto px = [&](double x) { return (x - g.x0) / res; };
  const auto py = [&](double y) { return g.ny - 1 - (y - g.y0) / res; };
  // The robot: its disc and a heading tick.
  const Eigen::Vector3i robot_col = collided_ ? Eigen::Vector3i(220, 40, 30) : Eigen::Vector3i(30, 90, 200);
  for (double a = 0; a < 2 * kPi; a += 0.05) {
    Dot(out, px(pose_.x + room_.robot_radius * std::cos(a)), py(pose_.y + room_.robot_radius * std::sin(a)), 1.0, robot_col);
  }
  for (double t = 0; t <= room_.robot_radius; t += 0.01) {
    Dot(out, px(pose_.x + t * std::cos(pose_.yaw)), py(pose_.y + t * std::sin(pose_.yaw)), 1.0, robot_col);
  }
  return true;
}

void NavEnvironment::DrawPath(RgbImage& map, const std::vector<Eigen::Vector2d>& path, const Eigen::Vector3i& color) const {
  const double res = 1.0 / kMapPxPerM;
  const double x0 = room_.room[0] - 0.1, y0 = room_.room[2] - 0.1;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double len = (path[k + 1] - path[k]).norm();
    for (double t = 0; t <= len; t += 0.01) {
      const Eigen::Vector2d p = path[k] + (len > 0 ? t / len : 0.0) * (path[k + 1] - path[k]);
      Dot(map, (p.x() - x0) / res, map.height - 1 - (p.y() - y0) / res, 1.5, color);
    }
  }
}

void NavEnvironment::PlanRoutes() {
  planned_ = true;
  const OccupancyGrid g = Map(room_.robot_radius + kPlanMargin_m);
  const std::vector<double> clearance = ClearanceField(g, kClearance_m);  // shared by the (up to 4) plans below
  // Rays from the furniture to a side wall block one way round: blocking
  // upwards (+y) from every piece leaves only the way below all of them (the
  // robot's left, facing -x). Where that way is closed, the ray from the
  // pieces' centre alone is used (the route may then pass between them).
  std::vector<Eigen::Vector2d> pieces;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const char* slot : {"table", "chair"}) {
    const auto& pose = spec_.params.at(slot).at("pose");
    pieces.emplace_back(pose.at(0).get<double>(), pose.at(1).get<double>());
    centre += 0.5 * pieces.back();
  }
  const Eigen::Vector2d start(room_.start.x, room_.start.y);
  const Eigen::Vector2d goal(0.5 * (room_.target[0] + room_.target[1]), 0.5 * (room_.target[2] + room_.target[3]));
  const bool heading_neg_x = std::cos(room_.start.yaw) < 0;
  for (int demo = 0; demo < 2; ++demo) {
    const bool block_up = (demo == 0) == heading_neg_x;
    const auto d = static_cast<std::size_t>(demo);
    for (const bool all : {true, false}) {
      std::vector<std::uint8_t> blocked(g.cells.size(), 0);
      for (const Eigen::Vector2d& p : all ? pieces : std::vector<Eigen::Vector2d>{centre}) {
        const int cx = g.Ix(p.x());
        if (cx < 0 || cx >= g.nx) continue;
        for (int iy = g.Iy(p.y()); iy >= 0 && iy < g.ny; iy += block_up ? 1 : -1) blocked[static_cast<std::size_t>(iy * g.nx + cx)] = 1;
      }
      routes_[d] = PlanPath(g, clearance, blocked, start, goal);
      route_around_all_[d] = all;
      if (!routes_[d].empty()) break;
    }
    route_found_[d] = !routes_[d].empty();
  }
}

const std::vector<Eigen::Vector2d>& NavEnvironment::Route(int demo) {
  if (!planned_) PlanRoutes();
  auto d = static_cast<std::size_t>(demo % 2);
  if (!route_found_[d]) d = 1 - d;
  return routes_[d];
}

int NavEnvironment::routes_found() {
  if (!planned_) PlanRoutes();
  return (route_found_[0] ? 1 : 0) + (route_found_[1] ? 1 : 0);
}

nlohmann::json NavEnvironment::Info() const {
  nlohmann::json j{{"steps", steps_}, {"collided", collided_}};
  if (collided_) j["collision_with"] = collision_with_;
  if (planned_) {
    j["routes_found"] = (route_found_[0] ? 1 : 0) + (route_found_[1] ? 1 : 0);
    j["routes_around_all_furniture"] = (route_found_[0] && route_around_all_[0] ? 1 : 0) + (route_found_[1] && route_around_all_[1] ? 1 : 0);
  }
  return j;
}

// ---- The task ---------------------------------------------------------------

NavTask::NavTask(const TaskOptions& options)
    : options_(options),
      room_(NavRoom::Load(options.config_file.empty() ? AssetDir() / "tasks" / "nav_room.json"
                                                      : std::filesystem::path(options.config_file))) {
  if (options_.objects_dir.empty()) return;
  objects_ = ObjectFiles(options_);
  for (const auto& f : objects_) ImportFurniture(f, options_.object_scale);  // a bad file is named now
}

EnvSpec NavTask::Sample(std::uint64_t seed, std::int64_t index) const {
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(index), HashString("nav")));
  EnvSpec spec;
  spec.task = name();
  spec.seed = seed;
  spec.index = index;
  const auto& fr = room_.furniture_range;
  std::vector<Polygon> placed;
  for (const char* slot : {"table", "chair"}) {
    nlohmann::json f;
    Shape shape;
    if (objects_.empty()) {
      f = std::string(slot) == "table" ? SampleTable(rng) : SampleChair(rng);
      shape = Shape::Compound(FurniturePieces(f));
    } else {
      const std::vector<std::string> mine = ObjectFilesForStream(objects_, seed, options_.object_split);
      f = {{"file", mine[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(mine.size()) - 1))]},
           {"scale", options_.object_scale}};
      shape = ImportFurniture(f["file"].get<std::string>(), options_.object_scale).collision;
    }
    // The chair does not stand inside the table: up to 50 draws for a pose
    // whose footprint's hull keeps 5 cm from the table's (then the last one).
    for (int attempt = 0; attempt < 50; ++attempt) {
      f["pose"] = {rng.Uniform(fr[0], fr[1]), rng.Uniform(fr[2], fr[3]), rng.Uniform(fr[4], fr[5])};
      std::vector<Polygon> fp;
      Footprints(shape, Planar(f["pose"][0], f["pose"][1], f["pose"][2]), room_.robot_height, fp);
      std::vector<Eigen::Vector2d> all;
      for (const auto& p : fp) all.insert(all.end(), p.begin(), p.end());
      const Polygon hull = ConvexHull2(all);
      bool clear = true;
      for (const auto& other : placed) {
        for (const auto& v : hull) clear = clear && DistanceOutside(other, v) > 0.05;
        for (const auto& v : other) clear = clear && DistanceOutside(hull, v) > 0.05;
      }
      if (clear || attempt == 49) {
        placed.push_back(hull);
        break;
      }
    }
    spec.params[slot] = f;
  }
  return spec;
}

std::unique_ptr<Environment> NavTask::Make(const EnvSpec& spec, Renderer* renderer) const {
  return std::make_unique<NavEnvironment>(room_, spec, renderer);
}

Eigen::VectorXd NavTask::ExpertAction(Environment& env, int demo) const {
  auto& nav = dynamic_cast<NavEnvironment&>(env);
  const auto& path = nav.Route(demo);
  if (path.empty()) return NavAction(NavPrimitive::kForward);  // no way: the episode will fail
  const Pose2 p = nav.pose();
  const Eigen::Vector2d here(p.x, p.y);
  // Pure pursuit on the planned path: the first point at least kLookahead_m
  // beyond the closest one.
  std::size_t closest = 0;
  double best = 1e18;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const double d = (path[i] - here).squaredNorm();
    if (d < best) best = d, closest = i;
  }
  std::size_t aim = closest;
  while (aim + 1 < path.size() && (path[aim] - here).norm() < kLookahead_m) ++aim;
  const Eigen::Vector2d d = path[aim] - here;
  const double error = Wrap(std::atan2(d.y(), d.x()) - p.yaw);
  if (error > kTurnThreshold_rad) return NavAction(NavPrimitive::kLeft);
  if (error < -kTurnThreshold_rad) return NavAction(NavPrimitive::kRight);
  return NavAction(NavPrimitive::kForward);
}

nlohmann::json NavTask::prior_architecture() const {
  return {{"latent_dim", 10},
          {"image_size", 100},  // the 200 x 200 RGB-D, box-filtered by 2 (CPU cost)
          {"image_channels", 4},
          {"action_dim", 4},
          {"net_action_dim", 4},
          {"sequence", true},
          {"window", 3},
          {"loss", "cross-entropy"},
          {"image_branches", {"1:16x5/2,32x3/2,32x3", "3:16x5/2,32x3/2,32x3"}},  // depth, RGB: separate CNNs, as the paper's (docs/LEARNING.md)
          {"decoder_hidden", {128, 128}}};
}

Viewpoint NavTask::SamplesView(const EnvSpec& /*spec*/) const {
  return {Eigen::Vector3d(-2.2, -2.2, 8.4), Eigen::Vector3d(-2.2, 0.3, 0.0), 50.0 * std::numbers::pi / 180.0};
}

ScaleBar NavTask::SamplesScaleBar(const EnvSpec& /*spec*/) const { return {Eigen::Vector3d(-3.9, -1.6, 0.0), 1.0, "1 m on the floor"}; }

// The room from high above its right wall.
Viewpoint NavTask::VideoView() const {
  return {Eigen::Vector3d(-2.15, -4.2, 6.8), Eigen::Vector3d(-2.15, 0.25, 0.0), 50.0 * std::numbers::pi / 180.0};
}

}  // namespace pac
