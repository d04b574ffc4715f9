#include "core/sim/world.h"

#include <gtest/gtest.h>

#include <cstring>

namespace pac {
namespace {

TEST(WorldTest, SameDescriptionSteppedTheSameEndsBitIdentical) {
  const SceneDesc scene = LoadScene("tabletop");
  // Give the cube something to do: drop it tilted from above the table.
  SceneDesc s = scene;
  BodyDesc& cube = s.bodies[static_cast<std::size_t>(s.BodyIndex("cube"))];
  cube.X_WB.translation().z() = 0.3;
  cube.X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  World a(s), b(s);
  for (int i = 0; i < 2000; ++i) {
    a.Step();
    b.Step();
  }
  ASSERT_EQ(a.steps(), 2000);
  for (int i = 0; i < a.num_bodies(); ++i) {
    const Eigen::Matrix4d pa = a.BodyPose(i).matrix(), pb = b.BodyPose(i).matrix();
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), sizeof(double) * 16), 0) << "body " << i;
  }
  // And it really moved: the cube fell and came to rest on the table.
  const Eigen::Vector3d p = a.BodyPose(a.scene().BodyIndex("cube")).translation();
  EXPECT_NEAR(p.z(), 0.025, 2e-3);
}

TEST(WorldTest, CubeRestsOnTheTable) {
  World w(LoadScene("tabletop"));
  w.Step(240);
  const int cube = w.scene().BodyIndex("cube");
  const Eigen::Vector3d p = w.BodyPose(cube).translation();
  EXPECT_NEAR(p.x(), 0.5, 1e-3);
  EXPECT_NEAR(p.y(), 0.1, 1e-3);
  EXPECT_NEAR(p.z(), 0.025, 1e-3);
  EXPECT_LT(w.BodyLinearVelocity(cube).norm(), 1e-3);
  EXPECT_GT(w.NumContacts(), 0);
  EXPECT_NEAR(w.time_s(), 1.0, 1e-12);
}

TEST(WorldTest, FreeFallFollowsGravityAtTheFixedRate) {
  SceneDesc s;
  s.name = "fall";
  BodyDesc ball;
  ball.name = "ball";
  ball.shape = Shape::Sphere(0.05);
  ball.mass_kg = 1.0;
  ball.X_WB.translation() = Eigen::Vector3d(0, 0, 10);
  s.bodies.push_back(ball);
  World w(s);
  w.Step(240);  // 1 s
  // Semi-implicit Euler: z = z0 - g dt^2 n (n + 1) / 2.
  const double dt = 1.0 / 240.0, n = 240;
  EXPECT_NEAR(w.BodyPose(0).translation().z(), 10.0 - 9.81 * dt * dt * n * (n + 1) / 2, 1e-3);
  EXPECT_NEAR(w.BodyLinearVelocity(0).z(), -9.81, 1e-3);
}

TEST(WorldTest, TriangleMeshesCollide) {
  // A static triangle-mesh ground (two triangles) catches a dynamic box.
  auto ground = std::make_shared<TriangleMesh>();
  ground->vertices = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  ground->normals.assign(4, Eigen::Vector3f::UnitZ());
  ground->indices = {0, 1, 2, 0, 2, 3};
  SceneDesc s;
  s.name = "mesh";
  BodyDesc g;
  g.name = "ground";
  g.shape = Shape::Mesh(ground);
  s.bodies.push_back(g);
  BodyDesc box;
  box.name = "box";
  box.shape = Shape::Mesh(std::make_shared<TriangleMesh>(Tessellate(Shape::Box(0.1, 0.1, 0.1))));
  box.mass_kg = 0.2;
  box.X_WB.translation() = Eigen::Vector3d(0, 0, 0.3);
  s.bodies.push_back(box);
  World w(s);
  w.Step(480);
  EXPECT_NEAR(w.BodyPose(1).translation().z(), 0.05, 5e-3);
}

TEST(WorldTest, FrictionSettingsReachBullet) {
  // A box on a 20 degree slope (tan 20 = 0.36) of friction 1: the pair's coefficient is the
  // geometric mean, sqrt(0.6) = 0.77 sticks, sqrt(0.01) = 0.1 slides.
  auto run = [](double mu) {
    SceneDesc s;
    s.name = "slope";
    s.world.lateral_friction = mu;
    BodyDesc slope;
    slope.name = "slope";
    slope.shape = Shape::Box(2, 2, 0.1);
    slope.X_WB.linear() = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    slope.lateral_friction = 1.0;
    s.bodies.push_back(slope);
    BodyDesc box;
    box.name = "box";
    box.shape = Shape::Box(0.1, 0.1, 0.1);
    box.mass_kg = 0.5;
    box.X_WB.linear() = slope.X_WB.linear();
    box.X_WB.translation() = slope.X_WB.linear() * Eigen::Vector3d(0, 0, 0.1);
    s.bodies.push_back(box);
    World w(s);
    w.Step(240);
    return (w.BodyPose(1).translation() - box.X_WB.translation()).norm();
  };
  EXPECT_LT(run(0.6), 0.01);
  EXPECT_GT(run(0.01), 0.8);  // a = g (sin 20 - 0.1 cos 20) = 2.4 m/s^2: 1.2 m in 1 s
}

}  // namespace
}  // namespace pac
