#pragma once
// Vision-based indoor navigation (closed loop), as the paper sets it up (docs/TASKS.md): a round mobile base
// with a front RGB-D camera (200 x 200) among one table and one chair placed
// between a fixed start and a target region marked by a red box. Actions: four
// motion primitives (the arg max of a 4-vector of scores). The base moves
// kinematically; every move is swept for collisions. Success (cost 0): the
// base's centre inside the target region within 100 steps, never colliding.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/tasks/task.h"

namespace pac {

enum class NavPrimitive { kForward = 0, kBackward = 1, kLeft = 2, kRight = 3 };
inline constexpr double kNavStep_m = 0.20;
inline constexpr double kNavTurn_rad = 0.20;
Eigen::VectorXd NavAction(NavPrimitive p);  // one-hot scores
const char* NavPrimitiveName(NavPrimitive p);

// An SE(2) pose of the base: x, y (m), yaw (rad).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// The room, from a JSON file (assets/tasks/nav_room.json by default): its
// fixed bodies as a scene, and the "nav" section.
struct NavRoom {
  std::string file;
  SceneDesc scene;
  Pose2 start;
  std::array<double, 4> target{};  // x0, x1, y0, y1
  std::array<double, 6> furniture_range{};  // x0, x1, y0, y1, yaw0, yaw1
  std::array<double, 4> room{};    // x0, x1, y0, y1 (inside the walls)
  double robot_radius = 0.25, robot_height = 1.15;
  int max_steps = 100;
  // Throws InputError naming the file on a bad file (or sizes beyond its limits), and when the start lies
  // inside one of its bodies or outside the room.
  static NavRoom Load(const std::filesystem::path& file);
  bool InTarget(double x, double y) const { return x >= target[0] && x <= target[1] && y >= target[2] && y <= target[3]; }
};

// A top-down occupancy grid: cells whose centre lies within `inflation` of an
// obstacle's footprint (every piece below the robot's height).
struct OccupancyGrid {
  double x0 = 0.0, y0 = 0.0, resolution = 0.05;
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> cells;  // row-major (iy * nx + ix), 1 = occupied
  bool Occupied(int ix, int iy) const {
    return ix < 0 || iy < 0 || ix >= nx || iy >= ny || cells[static_cast<std::size_t>(iy * nx + ix)] != 0;
  }
  // The cell of a coordinate; one outside the grid (or not a number) is the
  // nearest index just outside it, -1 or n, so a body far away (a room file
  // may place one at 1e100 m) converts without overflow.
  int Ix(double x) const { return Index(std::floor((x - x0) / resolution), nx); }
  int Iy(double y) const { return Index(std::floor((y - y0) / resolution), ny); }
  static int Index(double c, int n) { return !(c >= 0.0) ? -1 : c >= n ? n : static_cast<int>(c); }
  Eigen::Vector2d Centre(int ix, int iy) const { return {x0 + (ix + 0.5) * resolution, y0 + (iy + 0.5) * resolution}; }
};

class NavEnvironment;

class NavTask : public Task {
 public:
  // options.config_file: a room JSON instead of the default; options.objects_dir:
  // mesh files used as furniture instead of the procedural table and chair.
  explicit NavTask(const TaskOptions& options = {});
  std::string name() const override { return "nav"; }
  EnvSpec Sample(std::uint64_t seed, std::int64_t index) const override;
  std::unique_ptr<Environment> Make(const EnvSpec& spec, Renderer* renderer) const override;
  // Demo 0 goes around the furniture on the robot's left, demo 1 on its right
  // (the other way where one is blocked): a planner on the occupancy grid and
  // a follower that turns its path into primitives.
  Eigen::VectorXd ExpertAction(Environment& env, int demo) const override;
  int demos_per_env() const override { return 2; }
  int expert_version() const override { return 2; }  // 2: routes keep 0.4 m of clearance beyond the margin
  ActionCoding action_coding() const override { return {4, 0, false}; }  // scores over the four primitives
  nlohmann::json prior_architecture() const override;
  Viewpoint SamplesView(const EnvSpec& spec) const override;
  ScaleBar SamplesScaleBar(const EnvSpec& spec) const override;
  Viewpoint VideoView() const override;
  const NavRoom& room() const { return room_; }

 private:
  TaskOptions options_;
  NavRoom room_;
  std::vector<std::string> objects_;
};

class NavEnvironment : public Environment {
 public:
  NavEnvironment(const NavRoom& room, EnvSpec spec, Renderer* renderer);
  ~NavEnvironment() override;
  const EnvSpec& spec() const override { return spec_; }
  void Reset() override;
  const Observation& Observe() override;
  void RenderObservation(CameraImages& out) override;
  void Act(const Eigen::VectorXd& action) override;
  bool done() const override { return done_; }
  bool success() const override { return success_; }
  double cost() const override { return success_ ? 0.0 : 1.0; }
  int action_dim() const override { return 4; }
  const World& world() const override { return *world_; }
  const SceneDesc& scene() const override { return scene_; }
  std::int64_t steps() const override { return steps_; }
  RenderOptions ObservationRenderOptions() const override;
  nlohmann::json Info() const override;
  Camera TaskCamera() const override { return FrontCamera(); }
  double time_s() const override { return 0.25 * static_cast<double>(steps_); }
  double decision_period_s() const override { return 0.25; }
  // Forward or backward from the twist's x, a turn from its yaw rate, whichever
  // is larger; the twist is in the robot's frame (driving is robot-centric).
  Eigen::VectorXd TwistAction(const Twist& twist) const override;
  Eigen::Isometry3d EndEffectorPose() const override;
  // The room from above, 50 px per metre: obstacles dark, the inflated
  // margin the expert keeps grey, the target region red, the expert's routes
  // once planned (left green, right orange), the trajectory and the robot's
  // disc blue.
  bool DrawMap(RgbImage& out) const override;

  const NavRoom& room() const { return room_; }
  Pose2 pose() const { return pose_; }
  const std::vector<Pose2>& trajectory() const { return trajectory_; }
  bool collided() const { return collided_; }
  // The name of the body the last move would have run into ("" if none).
  const std::string& collision_with() const { return collision_with_; }
  // The front camera at the base's pose.
  Camera FrontCamera() const;
  // Places the base (tests, the studio); the trajectory restarts there.
  void SetPose(const Pose2& pose);
  // Whether primitive p from the current pose would collide, swept in steps of
  // at most 1 cm and 0.02 rad; names the body in `with`.
  bool MoveCollides(NavPrimitive p, std::string* with = nullptr);
  // The room's obstacles (walls, fixed pieces, furniture) on a grid,
  // inflated by `inflation_m`.
  OccupancyGrid Map(double inflation_m, double resolution_m = 0.05) const;
  // Draws a path (e.g. Route(demo)) onto a DrawMap image in `color`.
  void DrawPath(RgbImage& map, const std::vector<Eigen::Vector2d>& path, const Eigen::Vector3i& color) const;
  // The expert's path for demo 0 or 1 (both planned on the first call), and whether each route exists.
  const std::vector<Eigen::Vector2d>& Route(int demo);
  int routes_found();
  // Whether demo's route passes all the furniture on one side (not between pieces).
  bool route_around_all(int demo) { return routes_found() > 0 && route_around_all_[static_cast<std::size_t>(demo % 2)]; }

 private:
  Pose2 Apply(const Pose2& p, NavPrimitive m) const;
  bool Collides(const Pose2& p, std::string* with);
  void PlanRoutes();

  NavRoom room_;  // a copy: an environment may outlive its task
  EnvSpec spec_;
  Renderer* renderer_;
  Renderer::BodySet bodies_ = 0;  // this environment's meshes in the renderer (shared by a worker's lockstep batch)
  SceneDesc scene_;
  std::unique_ptr<World> world_;
  int robot_body_ = 0;
  std::vector<bool> obstacle_;  // per body
  std::map<std::size_t, Shape> map_shapes_;  // bodies drawn on the map by other shapes (imported meshes: their hulls)
  Pose2 pose_;
  std::vector<Pose2> trajectory_;
  std::int64_t steps_ = 0;
  bool done_ = false, success_ = false, collided_ = false;
  std::string collision_with_;
  Observation observation_;
  RenderTarget target_;
  std::vector<Eigen::Isometry3d> poses_;
  bool planned_ = false;
  std::array<std::vector<Eigen::Vector2d>, 2> routes_;
  std::array<bool, 2> route_found_{};
  std::array<bool, 2> route_around_all_{};  // passing every piece on the same side
  mutable std::unique_ptr<OccupancyGrid> map_obstacles_, map_margin_;  // for DrawMap, built once
};

}  // namespace pac
