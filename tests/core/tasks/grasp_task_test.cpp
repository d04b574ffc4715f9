#include "core/tasks/grasp_task.h"

#include <gtest/gtest.h>

#include <set>

#include <map>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include <fstream>

#include "core/scene/mesh_io.h"
#include "core/tasks/mug.h"
#include "core/util/error.h"
#include "datasets/image_io.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

TEST(MugTest, SampledMugsStayInSpecRangesAndAreConsistent) {
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const MugParams p = MugParams::Sample(rng);
    ASSERT_GE(2 * p.radius_m, 0.085);
    ASSERT_LE(2 * p.radius_m, 0.13);
    ASSERT_GE(p.mass_kg, 0.1);
    ASSERT_LE(p.mass_kg, 0.5);
    ASSERT_LT(p.handle_height_m + p.handle_radius_m, p.height_m);  // the handle stays below the rim
    ASSERT_GT(p.handle_height_m - p.handle_radius_m, 0.0);
  }
  const MugModel m = BuildMug(MugParams{});
  // The centre of mass is inside the body, a little towards the handle (+x), below half height.
  EXPECT_GT(m.com_M.x(), 0.0);
  EXPECT_LT(m.com_M.x(), 0.02);
  EXPECT_NEAR(m.com_M.y(), 0.0, 1e-12);
  EXPECT_GT(m.com_M.z(), 0.0);
  EXPECT_LT(m.com_M.z(), 0.05);
  EXPECT_GT(m.inertia_diagonal.minCoeff(), 0.0);
}

TEST(GraspTaskTest, SamplesAreReproducibleAndDiffer) {
  GraspTask task;
  EXPECT_EQ(task.Sample(3, 17).params, task.Sample(3, 17).params);
  EXPECT_NE(task.Sample(3, 17).params, task.Sample(3, 18).params);
  EXPECT_NE(task.Sample(3, 17).params, task.Sample(4, 17).params);
}

TEST(GraspTaskTest, ExpertLiftsTheMugByTheRimAndRunsAreDeterministic) {
  EglContext context;
  Renderer renderer;
  GraspTask task;
  const EnvSpec spec = task.Sample(0, 5);
  auto run = [&](int demo) {
    auto env = task.Make(spec, &renderer);
    const Observation& obs = env->Observe();
    EXPECT_EQ(obs.depth.width, 128);
    env->Act(task.ExpertAction(*env, demo));
    return env;
  };
  auto env = run(2);
  ASSERT_TRUE(env->done());
  EXPECT_TRUE(env->success());
  EXPECT_EQ(env->cost(), 0.0);
  const int mug = env->scene().BodyIndex("mug");
  const double z = env->world().BodyPose(mug).translation().z();
  EXPECT_GT(z, 0.12);  // lifted about 15 cm from resting
  // Save what happened, from the side, for a person to look at.
  Camera side;
  side.width = 320;
  side.height = 240;
  side.fov_y_rad = 0.8;
  side.X_WC = LookAt({0.5, -0.8, 0.35}, {0.5, 0.0, 0.15}, {0, 0, 1});
  RenderTarget target;
  CameraImages images;
  renderer.SetScene(env->scene());
  RenderCameraImages(renderer, target, side, env->world().VisualPoses(), images);
  WritePng(test::OutputDir("grasp_side") / "after_grasp.png", images.rgb);
  // The same spec and demo give the same final state, bit for bit.
  auto again = run(2);
  EXPECT_EQ(again->world().BodyPose(mug).matrix(), env->world().BodyPose(mug).matrix());
  // Other demos grasp elsewhere on the rim.
  const Eigen::VectorXd a0 = task.ExpertAction(*env, 0), a1 = task.ExpertAction(*env, 1);
  EXPECT_GT((a0.head<2>() - a1.head<2>()).norm(), 0.02);
}

TEST(GraspTaskTest, TheObservationShowsTheMugButNotTheArm) {
  EglContext context;
  Renderer renderer;
  GraspTask task;
  auto env = task.Make(task.Sample(0, 1), &renderer);
  const DepthImage& d = env->Observe().depth;
  // Table at 0.7 m everywhere except the mug, which is nearer but no more than
  // its height (at most 12 cm): the arm, which would be far nearer, is not in view.
  int table = 0, mug = 0;
  float nearest = 1.0f;
  for (const float v : d.data) {
    if (std::abs(v - 0.7f) < 1e-3f) ++table;
    if (v < 0.699f) ++mug;
    nearest = std::min(nearest, v);
  }
  EXPECT_GT(mug, 20);
  EXPECT_EQ(table + mug, static_cast<int>(d.data.size()));
  EXPECT_GE(nearest, 0.7f - 0.12f - 1e-3f);
}

TEST(GraspTaskTest, ExpertSucceedsOnAtLeast95PercentOfEnvironments0To199) {
  // Each environment with one of its five rim grasps (index mod 5), so every mode is tried 40 times.
  GraspTask task;
  int successes = 0;
  std::vector<int> failed;
  for (int i = 0; i < 200; ++i) {
    auto env = task.Make(task.Sample(0, i), nullptr);
    env->Act(task.ExpertAction(*env, i % 5));
    if (env->success()) {
      ++successes;
    } else {
      failed.push_back(i);
    }
  }
  EXPECT_GE(successes, 190) << "failed environments: " << ::testing::PrintToString(failed);
}

TEST(GraspTaskTest, ExpertGraspsImportedMugMeshesByTheirRim) {
  // OBJ files of mugs, written here, read back through assimp as a user's objects would be.
  const auto dir = test::OutputDir("grasp_objects");
  Rng rng(11);
  for (int k = 0; k < 6; ++k) {
    WriteObj(dir / ("mug_" + std::to_string(k) + ".obj"), BuildMug(MugParams::Sample(rng)).mesh);
  }
  TaskOptions options;
  options.objects_dir = dir.string();
  GraspTask task(options);
  int successes = 0;
  std::vector<int> failed;
  for (int i = 0; i < 100; ++i) {
    const EnvSpec spec = task.Sample(0, i);
    ASSERT_TRUE(spec.params.contains("object"));
    auto env = task.Make(spec, nullptr);
    env->Act(task.ExpertAction(*env, i % 5));
    if (env->success()) {
      ++successes;
    } else {
      failed.push_back(i);
    }
  }
  // The issue asks for 80%; 98 of 100 succeed with SAT contacts (70 with GJK).
  EXPECT_GE(successes, 80) << "failed: " << ::testing::PrintToString(failed);
}

TEST(GraspTaskTest, ObjectSplitDealsDisjointMugsToDemonstrationTrainingAndTest) {
  const auto dir = test::OutputDir("grasp_objects_split");
  Rng rng(12);
  for (int k = 0; k < 7; ++k) WriteObj(dir / ("mug_" + std::to_string(k) + ".obj"), BuildMug(MugParams::Sample(rng)).mesh);
  TaskOptions options;
  options.objects_dir = dir.string();
  const auto all = ObjectFiles(options);
  ASSERT_EQ(all.size(), 7u);
  // Without a split every stream draws from every mug: one distribution for training and test.
  std::map<std::uint64_t, std::set<std::string>> seen;
  const GraspTask whole(options);
  for (int i = 0; i < 60; ++i) seen[kTestStream].insert(whole.Sample(kTestStream, i).params["object"]["file"].get<std::string>());
  EXPECT_EQ(seen[kTestStream].size(), 7u);
  // With one: three disjoint parts, dealt in turn; validation draws from the training part.
  options.object_split = true;
  const GraspTask split(options);
  seen.clear();
  for (const std::uint64_t s : {kDemoStream, kTrainStream, kTestStream, kValidStream}) {
    for (int i = 0; i < 60; ++i) seen[s].insert(split.Sample(s, i).params["object"]["file"].get<std::string>());
  }
  EXPECT_EQ(seen[kDemoStream], (std::set<std::string>{all[0], all[3], all[6]}));
  EXPECT_EQ(seen[kTrainStream], (std::set<std::string>{all[1], all[4]}));
  EXPECT_EQ(seen[kTestStream], (std::set<std::string>{all[2], all[5]}));
  EXPECT_EQ(seen[kValidStream], seen[kTrainStream]);
  // The split is part of the options environments are made with (priors and certificates record it).
  EXPECT_TRUE(TaskOptionsFromJson(TaskOptionsJson(options)).object_split);
  EXPECT_NE(TaskOptionsHash(options), TaskOptionsHash(TaskOptions{dir.string(), 1.0, "", false}));
  // Two meshes cannot be split in three.
  const auto two = test::OutputDir("grasp_objects_split_two");
  for (int k = 0; k < 2; ++k) WriteObj(two / ("mug_" + std::to_string(k) + ".obj"), BuildMug(MugParams::Sample(rng)).mesh);
  options.objects_dir = two.string();
  try {
    GraspTask bad(options);
    ADD_FAILURE() << "two meshes split in three";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3 mesh files"), std::string::npos) << e.what();
  }
}

TEST(GraspTaskTest, BadObjectFoldersAreNamed) {
  const auto dir = test::OutputDir("grasp_objects_bad");
  TaskOptions options;
  options.objects_dir = (dir / "missing").string();
  EXPECT_THROW(GraspTask{options}, UsageError);
  std::filesystem::create_directories(dir / "empty");
  options.objects_dir = (dir / "empty").string();
  try {
    GraspTask task(options);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("holds no mesh files"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(dir / "junk");
  std::ofstream(dir / "junk" / "broken.stl") << "solid nothing\nendsolid\n";
  options.objects_dir = (dir / "junk").string();
  try {
    GraspTask task(options);
    FAIL();
  } catch (const InputError& e) {  // a file the user brought
    EXPECT_NE(std::string(e.what()).find("broken.stl"), std::string::npos) << e.what();
  }
}

TEST(GraspTaskTest, ABadGraspFails) {
  EglContext context;
  Renderer renderer;
  GraspTask task;
  auto env = task.Make(task.Sample(0, 2), &renderer);
  Eigen::VectorXd a = task.ExpertAction(*env, 0);
  a.head<2>() += Eigen::Vector2d(0.2, 0.0);  // 20 cm beside the mug
  env->Act(a);
  EXPECT_TRUE(env->done());
  EXPECT_FALSE(env->success());
  EXPECT_EQ(env->cost(), 1.0);
}

}  // namespace
}  // namespace pac
