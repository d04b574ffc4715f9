#include "core/scene/scene.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

TEST(SceneTest, TabletopHasTheIssuesLayout) {
  const SceneDesc s = LoadScene("tabletop");
  const BodyDesc& cube = s.bodies[static_cast<std::size_t>(s.BodyIndex("cube"))];
  EXPECT_EQ(cube.shape.type, ShapeType::kBox);
  EXPECT_TRUE(cube.shape.size.isApprox(Eigen::Vector3d::Constant(0.05)));
  EXPECT_TRUE(cube.X_WB.translation().isApprox(Eigen::Vector3d(0.5, 0.1, 0.025)));
  EXPECT_GT(cube.mass_kg, 0.0);
  const BodyDesc& top = s.bodies[static_cast<std::size_t>(s.BodyIndex("table_top"))];
  EXPECT_NEAR(top.X_WB.translation().z() + 0.5 * top.shape.size.z(), 0.0, 1e-12);  // table top at z = 0
  const Camera& cam = s.GetCamera(kTaskCamera);
  EXPECT_EQ(cam.width, 150);
  EXPECT_EQ(cam.height, 150);
  EXPECT_NEAR(cam.fov_y_rad, M_PI / 2, 1e-12);
  EXPECT_TRUE(cam.X_WC.translation().isApprox(Eigen::Vector3d(0.5, 0.0, 0.7)));
  EXPECT_NEAR(s.world.time_step_s, 1.0 / 240.0, 1e-15);
  EXPECT_EQ(s.world.solver_iterations, 150);
  EXPECT_DOUBLE_EQ(s.world.gravity_mps2, -9.81);
}

TEST(SceneTest, JsonRoundTripKeepsEverything) {
  const SceneDesc a = LoadScene("tabletop");
  const SceneDesc b = SceneFromJson(SceneToJson(a));
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (std::size_t i = 0; i < a.bodies.size(); ++i) {
    EXPECT_EQ(a.bodies[i].name, b.bodies[i].name);
    EXPECT_TRUE(a.bodies[i].X_WB.isApprox(b.bodies[i].X_WB, 1e-12)) << a.bodies[i].name;
    EXPECT_EQ(a.bodies[i].shape.size, b.bodies[i].shape.size);
    EXPECT_EQ(a.bodies[i].mass_kg, b.bodies[i].mass_kg);
  }
  EXPECT_TRUE(a.GetCamera("task").X_WC.isApprox(b.GetCamera("task").X_WC, 1e-12));
  EXPECT_NEAR(a.world.time_step_s, b.world.time_step_s, 1e-15);
}

TEST(SceneTest, UnknownSceneListsTheKnownOnes) {
  try {
    LoadScene("kitchen");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("kitchen"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tabletop"), std::string::npos);
  }
}

TEST(SceneTest, BadFilesAreNamedInTheError) {
  const auto dir = test::OutputDir("scene_test");
  const auto broken = dir / "broken.json";
  std::ofstream(broken) << "{ \"bodies\": [ {\"name\": ";
  try {
    LoadScene(broken.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(broken.string()), std::string::npos) << e.what();
  }
  // A number beyond a double's range is a JSON error too (fuzz_scene found
  // it escaping as nlohmann's out_of_range, naming no file).
  const auto overflow = dir / "overflow.json";
  std::ofstream(overflow) << " 0.3e538";
  try {
    LoadScene(overflow.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(overflow.string() + " is not valid JSON"), std::string::npos) << e.what();
  }
  // An integer field given a float or a huge integer (a cast to int would be
  // undefined, or wrap): refused with the field named.
  for (const auto& [text, needle] : {std::pair<std::string, std::string>{R"({"world": {"solver_iterations": 1.5e75}})", "solver_iterations = 1.5e+75 is not an integer in [1, 10000]"},
                                     {R"({"cameras": {"task": {"width": 4294967424}}})", "width = 4294967424 is not an integer in [1, 16384]"}}) {
    const auto bad = dir / "bad_int.json";
    std::ofstream(bad) << text;
    try {
      LoadScene(bad.string());
      FAIL() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
  // A robot whose URDF path is longer than the system allows (fuzz_scene:
  // std::filesystem's exception escaped, naming no scene).
  const auto long_name = dir / "long_name.json";
  std::ofstream(long_name) << R"({"robots": [{"name": "r", "urdf": "robots/)" << std::string(5000, 'x') << R"(.urdf"}]})";
  try {
    LoadScene(long_name.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(long_name.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("File name too long"), std::string::npos) << e.what();
  }
  const auto negative = dir / "negative.json";
  std::ofstream(negative) << R"({"bodies": [{"name": "b", "shape": {"type": "box", "size": [1, 1, 1]}, "mass": -1}]})";
  try {
    LoadScene(negative.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("negative mass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pac
