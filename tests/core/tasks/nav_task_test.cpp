#include "core/tasks/nav_task.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/scene/mesh_io.h"
#include "core/sim/world.h"
#include "core/util/assets.h"
#include "core/util/error.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Environment 0 with its table and chair moved to where a test wants them.
EnvSpec WithFurnitureAt(const NavTask& task, double tx, double ty, double cx, double cy, double yaw = 0.0) {
  EnvSpec spec = task.Sample(0, 0);
  spec.params["table"]["pose"] = {tx, ty, yaw};
  spec.params["chair"]["pose"] = {cx, cy, yaw};
  return spec;
}

// The default room with extra bodies, as a user's --task-config file.
std::string RoomWith(const std::string& name, const nlohmann::json& extra_bodies, const nlohmann::json& start = nullptr) {
  nlohmann::json j = nlohmann::json::parse(std::ifstream(AssetDir() / "tasks" / "nav_room.json"));
  for (const auto& b : extra_bodies) j["bodies"].push_back(b);
  if (!start.is_null()) j["nav"]["start"] = start;
  const auto file = test::OutputDir("nav_rooms") / (name + ".json");
  std::ofstream(file) << j.dump(2);
  return file.string();
}

TEST(NavTaskTest, ExpertReachesTheTargetOnAtLeast90PercentOfEnvironments0To199ByTwoRoutes) {
  NavTask task;
  int successes = 0, both = 0;
  std::vector<int> failed;
  for (int i = 0; i < 200; ++i) {
    auto env = task.Make(task.Sample(0, i), nullptr);
    auto& nav = dynamic_cast<NavEnvironment&>(*env);
    while (!env->done()) env->Act(task.ExpertAction(*env, i % 2));
    if (env->success()) {
      ++successes;
    } else {
      failed.push_back(i);
    }
    both += nav.routes_found() == 2 ? 1 : 0;
    EXPECT_LE(env->steps(), 100);
  }
  EXPECT_GE(successes, 180) << "failed: " << ::testing::PrintToString(failed);
  std::printf("nav expert: %d / 200 succeed; both routes exist in %d / 200 environments\n", successes, both);
  EXPECT_GE(both, 150);
}

TEST(NavTaskTest, TheTwoRoutesPassTheFurnitureOnDifferentSides) {
  NavTask task;
  int around_both_ways = 0;
  for (int i = 0; i < 20; ++i) {
    const EnvSpec spec = task.Sample(0, i);
    double cx = 0.0, cy = 0.0;
    for (const char* slot : {"table", "chair"}) {
      cx += 0.5 * spec.params[slot]["pose"][0].get<double>();
      cy += 0.5 * spec.params[slot]["pose"][1].get<double>();
    }
    std::array<double, 2> y_at_furniture{};
    std::array<std::vector<Pose2>, 2> driven;
    for (int demo = 0; demo < 2; ++demo) {
      auto env = task.Make(spec, nullptr);
      auto& nav = dynamic_cast<NavEnvironment&>(*env);
      // Where the planned route crosses the furniture's x.
      const auto& route = nav.Route(demo);
      for (std::size_t k = 1; k < route.size(); ++k) {
        if ((route[k - 1].x() - cx) * (route[k].x() - cx) <= 0) y_at_furniture[static_cast<std::size_t>(demo)] = route[k].y();
      }
      while (!env->done()) env->Act(task.ExpertAction(*env, demo));
      ASSERT_TRUE(env->success()) << "environment " << i << " demo " << demo;
      driven[static_cast<std::size_t>(demo)] = nav.trajectory();
    }
    // Facing -x, the robot's left is -y: demo 0 passes below the furniture's centre, demo 1 above.
    EXPECT_LT(y_at_furniture[0], cy) << "environment " << i;
    EXPECT_GT(y_at_furniture[1], cy) << "environment " << i;
    // The driven ways differ too: at the furniture they are at least 0.5 m apart.
    const auto y_at = [cx](const std::vector<Pose2>& t) {
      double best = 1e9, y = 0.0;
      for (const auto& p : t) {
        if (std::abs(p.x - cx) < best) best = std::abs(p.x - cx), y = p.y;
      }
      return y;
    };
    auto probe = task.Make(spec, nullptr);
    auto& nav = dynamic_cast<NavEnvironment&>(*probe);
    if (nav.route_around_all(0) && nav.route_around_all(1)) {
      EXPECT_GT(y_at(driven[1]) - y_at(driven[0]), 0.5) << "environment " << i;
      ++around_both_ways;
    }
  }
  EXPECT_GE(around_both_ways, 10) << "of 20 environments with both ways around all the furniture";
}

TEST(NavTaskTest, InAnOpenRoomTheExpertsRoutesKeepWellClearOfTheFurniture) {
  // The table and the chair one behind the other on the room's centre line:
  // more than 2 m free on either side. A shortest path would skim the
  // expert's 0.33 m margin; the routes keep 0.3 m beyond it everywhere.
  NavTask task;
  auto env = task.Make(WithFurnitureAt(task, -2.0, 0.25, -3.2, 0.25), nullptr);
  auto& nav = dynamic_cast<NavEnvironment&>(*env);
  const OccupancyGrid wide = nav.Map(0.25 + 0.08 + 0.3);
  for (int demo = 0; demo < 2; ++demo) {
    const auto& route = nav.Route(demo);
    ASSERT_FALSE(route.empty());
    for (const auto& p : route) {
      ASSERT_FALSE(wide.Occupied(wide.Ix(p.x()), wide.Iy(p.y()))) << "demo " << demo << " at (" << p.x() << ", " << p.y() << ")";
    }
  }
  ASSERT_TRUE(nav.route_around_all(0) && nav.route_around_all(1));
}

TEST(NavTaskTest, MovesIntoAWallOrAChairLegAreCollisions) {
  NavTask task;
  // Furniture out of the way in the room's front left corner.
  auto env = task.Make(WithFurnitureAt(task, -1.0, 2.3, -3.0, 2.4), nullptr);
  auto& nav = dynamic_cast<NavEnvironment&>(*env);
  // 0.1 m between the base's edge and the back wall's face (x = -5.5), facing it.
  nav.SetPose({-5.5 + 0.25 + 0.10, -1.0, kPi});
  std::string with;
  EXPECT_TRUE(nav.MoveCollides(NavPrimitive::kForward, &with));
  EXPECT_EQ(with, "wall_back");
  EXPECT_FALSE(nav.MoveCollides(NavPrimitive::kBackward));
  EXPECT_FALSE(nav.MoveCollides(NavPrimitive::kLeft));  // a round base turns in place
  env->Act(NavAction(NavPrimitive::kForward));
  EXPECT_TRUE(env->done());
  EXPECT_FALSE(env->success());
  EXPECT_EQ(env->cost(), 1.0);
  EXPECT_NEAR(nav.pose().x, -5.5 + 0.35, 1e-9);  // the move was not made

  // The chair at yaw 0 centred at (-3, 2.4): its front-right leg (+x, -y corner).
  const auto& chair = env->spec().params["chair"];
  const double half = 0.5 * chair["seat_m"].get<double>();
  const Eigen::Vector2d leg(-3.0 + half - 0.5 * chair["leg_m"].get<double>(), 2.4 - half + 0.5 * chair["leg_m"].get<double>());
  auto env2 = task.Make(WithFurnitureAt(task, -1.0, 2.3, -3.0, 2.4), nullptr);
  auto& nav2 = dynamic_cast<NavEnvironment&>(*env2);
  // Approaching the leg from -y, 5 cm between the base and the leg's face.
  nav2.SetPose({leg.x(), leg.y() - 0.5 * chair["leg_m"].get<double>() - 0.25 - 0.05, kPi / 2});
  EXPECT_TRUE(nav2.MoveCollides(NavPrimitive::kForward, &with));
  EXPECT_EQ(with, "chair");
  EXPECT_FALSE(nav2.MoveCollides(NavPrimitive::kBackward));
}

TEST(NavTaskTest, ASweptMoveCannotSlipPastAThinPole) {
  // A 1 cm pole beside the path: clear of the base before and after a forward
  // step, but inside the disc the base sweeps on the way (5 mm).
  const auto pole = nlohmann::json::parse(R"({"name": "pole", "shape": {"type": "cylinder", "radius": 0.01, "length": 1.5},
                                              "pose": {"xyz": [-0.6, 0.505, 0.75]}})");
  TaskOptions options;
  options.config_file = RoomWith("pole", nlohmann::json::array({pole}));
  NavTask task(options);
  auto env = task.Make(WithFurnitureAt(task, -1.0, 2.3, -3.0, 2.4), nullptr);
  auto& nav = dynamic_cast<NavEnvironment&>(*env);
  nav.SetPose({-0.5, 0.25, kPi});  // the step goes from x = -0.5 to -0.7, the pole at x = -0.6
  std::string with;
  EXPECT_TRUE(nav.MoveCollides(NavPrimitive::kForward, &with));
  EXPECT_EQ(with, "pole");
  // Both end poses alone are free: only the sweep finds it.
  nav.SetPose({-0.7, 0.25, kPi});
  EXPECT_FALSE(nav.MoveCollides(NavPrimitive::kLeft));
  nav.SetPose({-0.5, 0.25, kPi});
  EXPECT_FALSE(nav.MoveCollides(NavPrimitive::kLeft));
}

TEST(NavTaskTest, DepthOfTheBackWallAndTheRedBoxFromTheStart) {
  EglContext context;
  Renderer renderer;
  NavTask task;
  auto env = task.Make(WithFurnitureAt(task, -1.0, 2.3, -3.0, 2.4), &renderer);
  auto& nav = dynamic_cast<NavEnvironment&>(*env);
  // From the start, with nothing in between, the red box shows in RGB.
  CameraImages images;
  env->RenderObservation(images);
  const int box_id = env->scene().BodyIndex("target_box") + 1;
  int red = 0, red_box = 0;
  for (int v = 0; v < images.rgb.height; ++v) {
    for (int u = 0; u < images.rgb.width; ++u) {
      const int r = images.rgb.at(u, v, 0), g = images.rgb.at(u, v, 1), b = images.rgb.at(u, v, 2);
      const bool is_red = r > 60 && r > 3 * g && r > 3 * b;
      red += is_red ? 1 : 0;
      red_box += is_red && images.mask.at(u, v) == static_cast<std::uint32_t>(box_id) ? 1 : 0;
    }
  }
  EXPECT_GT(red, 100) << "red pixels from the start";
  EXPECT_GE(red_box, red * 95 / 100) << "red pixels that are the target box";
  // 1.85 m from the camera to the back wall (x = -5.5): every wall pixel's
  // depth puts its point on the wall within 1 cm.
  nav.SetPose({-3.5, -1.0, kPi});
  env->RenderObservation(images);
  const Camera cam = nav.FrontCamera();
  const int wall_id = env->scene().BodyIndex("wall_back") + 1;
  int wall = 0;
  double worst = 0.0;
  for (int v = 0; v < images.depth.height; ++v) {
    for (int u = 0; u < images.depth.width; ++u) {
      if (images.mask.at(u, v) != static_cast<std::uint32_t>(wall_id)) continue;
      ++wall;
      worst = std::max(worst, std::abs(cam.Unproject(u, v, images.depth.at(u, v)).x() + 5.5));
    }
  }
  EXPECT_GT(wall, 10000);
  EXPECT_LT(worst, 0.01);
  // The centre ray: 1.85 m away horizontally, 15 degrees down.
  EXPECT_NEAR(images.depth.at(100, 100), 1.85 / std::cos(15.0 * kPi / 180.0), 0.01);
  // The observation has RGB and depth of the task's size.
  const Observation& o = env->Observe();
  EXPECT_EQ(o.rgb.width, 200);
  EXPECT_EQ(o.depth.height, 200);
}

TEST(NavTaskTest, EpisodesAreDeterministic) {
  NavTask task;
  std::vector<Pose2> first;
  for (int run = 0; run < 2; ++run) {
    auto env = task.Make(task.Sample(4, 17), nullptr);
    while (!env->done()) env->Act(task.ExpertAction(*env, 1));
    const auto& t = dynamic_cast<NavEnvironment&>(*env).trajectory();
    if (run == 0) {
      first = t;
    } else {
      ASSERT_EQ(t.size(), first.size());
      for (std::size_t k = 0; k < t.size(); ++k) {
        EXPECT_EQ(t[k].x, first[k].x);
        EXPECT_EQ(t[k].yaw, first[k].yaw);
      }
    }
  }
}

TEST(NavTaskTest, BadRoomsAndFurnitureFilesAreNamed) {
  TaskOptions options;
  options.config_file = RoomWith("start_in_shelf", {}, {{"x", 0.95}, {"y", -1.85}, {"yaw", 0.0}});
  try {
    NavTask task(options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("start_in_shelf.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'shelf'"), std::string::npos) << e.what();
  }
  options.config_file = (test::OutputDir("nav_rooms") / "absent.json").string();
  EXPECT_THROW(NavTask{options}, InputError);
  const auto dir = test::OutputDir("nav_bad_furniture");
  std::ofstream(dir / "sofa.stl") << "solid nothing\nendsolid\n";
  TaskOptions bad;
  bad.objects_dir = dir.string();
  try {
    NavTask task(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sofa.stl"), std::string::npos) << e.what();
  }
}

TEST(NavTaskTest, FurnitureMeshesReplaceTheProceduralTableAndChair) {
  // A user's "furniture": OBJ files of a stool (a box on a post) and a box.
  const auto dir = test::OutputDir("nav_furniture");
  TriangleMesh stool = Tessellate(Shape::Box(0.5, 0.5, 0.05));
  for (auto& v : stool.vertices) v.z() += 0.45f;
  stool.Append(Tessellate(Shape::Cylinder(0.05, 0.45)));
  WriteObj(dir / "stool.obj", stool);
  WriteObj(dir / "crate.obj", Tessellate(Shape::Box(0.6, 0.4, 0.5)));
  TaskOptions options;
  options.objects_dir = dir.string();
  NavTask task(options);
  int successes = 0;
  for (int i = 0; i < 20; ++i) {
    const EnvSpec spec = task.Sample(0, i);
    ASSERT_TRUE(spec.params["table"].contains("file"));
    auto env = task.Make(spec, nullptr);
    while (!env->done()) env->Act(task.ExpertAction(*env, i % 2));
    successes += env->success() ? 1 : 0;
  }
  EXPECT_GE(successes, 18);
  // Driving straight at the furniture ends in a collision with it.
  auto env = task.Make(WithFurnitureAt(task, -2.0, 0.25, -3.5, 0.25), nullptr);
  while (!env->done()) env->Act(NavAction(NavPrimitive::kForward));
  auto& nav = dynamic_cast<NavEnvironment&>(*env);
  EXPECT_TRUE(nav.collided());
  EXPECT_EQ(nav.collision_with(), "table");
  EXPECT_NEAR(nav.pose().x, -2.0 + 0.3 + 0.25, 0.21);  // stopped within a step of the stool's or crate's edge
}

// Sizes a room file claims are checked before the planner's grid is made of
// them: a room of a million metres, a NaN start, an endless episode,
// furniture outside the room.
TEST(NavTaskTest, RoomsOfCraftedSizesAreRefusedNamingTheFile) {
  nlohmann::json j = nlohmann::json::parse(std::ifstream(AssetDir() / "tasks" / "nav_room.json"));
  const auto refused = [&](const std::string& name, nlohmann::json room, const std::string& needle) {
    const auto file = test::OutputDir("nav_rooms") / (name + ".json");
    std::ofstream(file) << room.dump();
    TaskOptions options;
    options.config_file = file.string();
    try {
      NavTask task(options);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  nlohmann::json huge = j;
  huge["nav"]["room"]["x"] = {-1e6, 1e6};
  refused("huge", huge, "larger than 100 m");
  nlohmann::json endless = j;
  endless["nav"]["max_steps"] = 1000000000;
  refused("endless", endless, "max_steps");
  nlohmann::json wide = j;
  wide["nav"]["robot_radius"] = 1e9;
  refused("wide", wide, "robot_radius");
  // fuzz_nav_room: furniture placed 1e116 m away overflowed the grid's index.
  nlohmann::json far = j;
  far["nav"]["furniture_range"]["x"] = {-4e116, -1.0};
  refused("far", far, "furniture_range");
}

}  // namespace
}  // namespace pac
