#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <fstream>

#include "core/robot/kinematics.h"
#include "core/robot/robot_model.h"
#include "core/scene/decompose.h"
#include "core/scene/mesh_io.h"
#include "core/sim/world.h"
#include "core/util/assets.h"
#include "core/util/error.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

std::filesystem::path ArmUrdf() { return AssetPath("robots/panda_like/panda_like.urdf"); }

// The published kinematics, written out independently of the URDF: modified
// (Craig) DH, X_{i-1,i} = RotX(alpha) TransX(a) RotZ(q) TransZ(d), then the flange.
Eigen::Isometry3d PublishedFlange(const Eigen::VectorXd& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    X = X * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()) * Eigen::Translation3d(a[i], 0, 0) *
        Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]);
  }
  return X * Eigen::Translation3d(0, 0, 0.107);
}

TEST(UrdfTest, OurArmLoadsWithItsJointsLimitsAndMasses) {
  const RobotModel m = LoadUrdf(ArmUrdf());
  EXPECT_EQ(m.name, "panda_like");
  EXPECT_EQ(m.links.front().name, "panda_link0");
  const auto act = m.ActuatedJoints();
  ASSERT_EQ(act.size(), 8u);  // seven arm joints and one finger; the other finger mimics it
  const JointDesc& j4 = m.joints[static_cast<std::size_t>(m.JointIndex("panda_joint4"))];
  EXPECT_EQ(j4.type, JointType::kRevolute);
  EXPECT_DOUBLE_EQ(j4.lower, -3.0718);
  EXPECT_DOUBLE_EQ(j4.upper, -0.0698);
  EXPECT_DOUBLE_EQ(j4.effort_limit, 87);
  const JointDesc& f2 = m.joints[static_cast<std::size_t>(m.JointIndex("panda_finger_joint2"))];
  EXPECT_EQ(f2.type, JointType::kPrismatic);
  ASSERT_TRUE(f2.mimic.has_value());
  EXPECT_EQ(f2.mimic->joint, m.JointIndex("panda_finger_joint1"));
  EXPECT_NEAR(m.TotalMass(), 3.06 + 2.34 + 2.36 + 2.38 + 2.43 + 3.5 + 1.47 + 0.45 + 0.68 + 2 * 0.05, 1e-9);
  // Every link but the pure frames has something to draw and to collide with.
  EXPECT_FALSE(m.links[static_cast<std::size_t>(m.LinkIndex("panda_link5"))].visuals.empty());
  EXPECT_FALSE(m.links[static_cast<std::size_t>(m.LinkIndex("panda_hand"))].collisions.empty());
}

TEST(KinematicsTest, ForwardKinematicsMatchesThePublishedPanda) {
  const RobotModel m = LoadUrdf(ArmUrdf());
  const KinematicChain chain(m, "panda_link0", "panda_link8");
  ASSERT_EQ(chain.dof(), 7);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  // Zero configuration: the flange at x = 0.088, z = 0.926 (docs/TASKS.md).
  EXPECT_TRUE(chain.Forward(q).translation().isApprox(Eigen::Vector3d(0.088, 0, 0.926), 1e-9));
  for (const Eigen::VectorXd& qc : {Eigen::VectorXd((Eigen::VectorXd(7) << 0, -0.785, 0, -2.356, 0, 1.571, 0.785).finished()),
                                    Eigen::VectorXd((Eigen::VectorXd(7) << 0.5, 0.3, -0.7, -1.9, 1.1, 2.2, -0.4).finished())}) {
    const Eigen::Isometry3d X = chain.Forward(qc), P = PublishedFlange(qc);
    EXPECT_LT((X.translation() - P.translation()).norm(), 1e-3);
    EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * P.linear()).angle(), 1e-6);
  }
}

TEST(KinematicsTest, JacobianMatchesFiniteDifferences) {
  const RobotModel m = LoadUrdf(ArmUrdf());
  const KinematicChain chain(m, "panda_link0", "panda_grasptarget");
  Eigen::VectorXd q(7);
  q << 0.3, -0.4, 0.2, -2.0, 0.3, 1.8, 0.6;
  const auto J = chain.Jacobian(q);
  const Eigen::Isometry3d X0 = chain.Forward(q);
  const double h = 1e-6;
  for (int i = 0; i < 7; ++i) {
    Eigen::VectorXd qh = q;
    qh[i] += h;
    const Eigen::Isometry3d X1 = chain.Forward(qh);
    const Eigen::Vector3d v = (X1.translation() - X0.translation()) / h;
    const Eigen::AngleAxisd dR(X1.linear() * X0.linear().transpose());
    const Eigen::Vector3d w = dR.angle() * dR.axis() / h;
    EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-5) << "joint " << i;
    EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-5) << "joint " << i;
  }
}

SceneDesc ArmScene() {
  SceneDesc s;
  s.name = "arm";
  RobotDesc r;
  r.name = "arm";
  r.model = std::make_shared<RobotModel>(LoadUrdf(ArmUrdf()));
  s.robots.push_back(r);
  return s;
}

TEST(MultibodyTest, BulletAgreesWithTheModelsKinematics) {
  World w(ArmScene());
  Eigen::VectorXd q(8);
  q << 0.4, -0.3, 0.5, -1.7, -0.6, 1.9, 0.8, 0.03;
  w.ResetJointPositions(0, q);
  EXPECT_TRUE(w.JointPositions(0).isApprox(q, 1e-6));
  const RobotModel& m = *w.robot(0).model;
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    const Eigen::Isometry3d a = w.LinkPose(0, static_cast<int>(l)), b = w.BulletLinkPose(0, static_cast<int>(l));
    EXPECT_LT((a.translation() - b.translation()).norm(), 1e-5) << m.links[l].name;
    EXPECT_LT(Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(), 1e-5) << m.links[l].name;
  }
  // And the chain from the model gives the same tool pose.
  const KinematicChain chain(m, "panda_link0", "panda_grasptarget");
  EXPECT_TRUE(chain.Forward(q.head(7)).isApprox(w.LinkPose(0, m.LinkIndex("panda_grasptarget")), 1e-6));
}

TEST(MultibodyTest, MotorsHoldAgainstGravityAndTrackVelocities) {
  World w(ArmScene());
  Eigen::VectorXd q(8);
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.02;
  w.ResetJointPositions(0, q);
  w.Step(240);  // zero velocity targets for 1 s
  EXPECT_LT((w.JointPositions(0) - q).cwiseAbs().maxCoeff(), 0.01);
  // Joint 1 at 0.5 rad/s for 1 s.
  Eigen::VectorXd v = Eigen::VectorXd::Zero(8);
  v[0] = 0.5;
  w.SetJointVelocityTargets(0, v);
  w.Step(240);
  EXPECT_NEAR(w.JointPositions(0)[0], 0.5, 0.02);
  // The mimic finger follows the driven one.
  v.setZero();
  v[7] = 0.01;  // opening at 1 cm/s
  w.SetJointVelocityTargets(0, v);
  w.Step(240);
  const RobotModel& m = *w.robot(0).model;
  const double f1 = w.JointPositions(0)[7];
  EXPECT_NEAR(f1, 0.03, 2e-3);
  // The mimic's position, from the link pose: the two fingers are symmetric about the hand.
  const Eigen::Isometry3d hand = w.LinkPose(0, m.LinkIndex("panda_hand"));
  const Eigen::Vector3d left = hand.inverse() * w.BulletLinkPose(0, m.LinkIndex("panda_leftfinger")).translation();
  const Eigen::Vector3d right = hand.inverse() * w.BulletLinkPose(0, m.LinkIndex("panda_rightfinger")).translation();
  EXPECT_NEAR(left.y(), f1, 1e-3);
  EXPECT_NEAR(right.y(), -f1, 1e-3);
}

TEST(UrdfTest, MeshesResolveThroughPackageAndRelativePaths) {
  const auto dir = test::OutputDir("urdf_mesh");
  std::filesystem::create_directories(dir / "my_robot" / "meshes");
  WriteObj(dir / "my_robot" / "meshes" / "block.obj", Tessellate(Shape::Box(0.1, 0.2, 0.3)));
  const auto urdf = dir / "my_robot" / "robot.urdf";
  std::ofstream(urdf) << R"(<robot name="r">
  <link name="base"><visual><geometry><mesh filename="package://my_robot/meshes/block.obj" scale="2 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/block.obj"/></geometry></collision></link>
  <link name="tip"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/></joint>
</robot>)";
  const RobotModel m = LoadUrdf(urdf);
  ASSERT_EQ(m.links.size(), 2u);
  const auto& vis = m.links[0].visuals.at(0).shape;
  ASSERT_EQ(vis.type, ShapeType::kMesh);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9), hi = -lo;
  for (const auto& v : vis.mesh->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  EXPECT_TRUE((hi - lo).isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.3f), 1e-5f));  // scaled by 2 along x
  EXPECT_EQ(m.joints[0].type, JointType::kContinuous);
  World w([&] {
    SceneDesc s;
    s.name = "mesh robot";
    RobotDesc r;
    r.name = "r";
    r.model = std::make_shared<RobotModel>(m);
    s.robots.push_back(r);
    return s;
  }());
  EXPECT_EQ(w.JointPositions(0).size(), 1);
}

// A U-shaped block: the U (x 0..0.3 m, z 0..0.2 m, a 0.1 x 0.1 m notch open
// upwards in the middle) extruded 0.1 m along y, as one closed mesh.
TriangleMesh UBlock() {
  const std::vector<Eigen::Vector2f> u = {{0.0f, 0.0f}, {0.3f, 0.0f}, {0.3f, 0.2f}, {0.2f, 0.2f},
                                          {0.2f, 0.1f}, {0.1f, 0.1f}, {0.1f, 0.2f}, {0.0f, 0.2f}};  // (x, z), counter-clockwise
  const std::vector<std::array<std::uint32_t, 3>> cap = {{0, 1, 4}, {0, 4, 5}, {1, 2, 3}, {1, 3, 4}, {0, 5, 6}, {0, 6, 7}};
  TriangleMesh m;
  const auto add = [&m](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
    const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
    for (const auto& p : {a, b, c}) {
      m.indices.push_back(static_cast<std::uint32_t>(m.vertices.size()));
      m.vertices.push_back(p);
      m.normals.push_back(n);
    }
  };
  const auto at = [&u](std::size_t i, float y) { return Eigen::Vector3f(u[i].x(), y, u[i].y()); };
  for (const auto& t : cap) {
    add(at(t[0], -0.05f), at(t[1], -0.05f), at(t[2], -0.05f));  // front (-y): counter-clockwise seen from -y
    add(at(t[0], 0.05f), at(t[2], 0.05f), at(t[1], 0.05f));
  }
  for (std::size_t i = 0; i < u.size(); ++i) {
    const std::size_t j = (i + 1) % u.size();
    add(at(i, -0.05f), at(i, 0.05f), at(j, 0.05f));
    add(at(i, -0.05f), at(j, 0.05f), at(j, -0.05f));
  }
  return m;
}

TEST(DecompositionTest, AConcaveMeshBecomesSeveralHullsAndAConvexOneStaysOne) {
  const auto u = std::make_shared<TriangleMesh>(UBlock());
  ASSERT_NEAR(ComputeMassProperties(*u).volume_m3, 0.05 * 0.1, 1e-6);  // closed, outward faces
  const DecompositionResult d = CollisionForMesh(u, "u");
  EXPECT_NEAR(d.fill, 5.0 / 6.0, 1e-3);
  ASSERT_EQ(d.shape.type, ShapeType::kCompound);
  EXPECT_GE(d.hulls, 2);
  double volume = 0.0;
  for (const auto& c : *d.shape.children) volume += ComputeMassProperties(*c.shape.mesh).volume_m3;
  EXPECT_NEAR(volume, 0.005, 0.1 * 0.005);  // the pieces cover the U, not its notch
  const auto box = std::make_shared<TriangleMesh>(Tessellate(Shape::Box(0.1, 0.2, 0.3)));
  const DecompositionResult b = CollisionForMesh(box, "box");
  EXPECT_EQ(b.shape.type, ShapeType::kMesh);
  EXPECT_EQ(b.hulls, 1);
}

TEST(DecompositionTest, ABallDroppedIntoAUrdfLinksNotchFallsIntoIt) {
  // With one hull the notch would be filled and the ball would stop on top at 0.21 m.
  const auto dir = test::OutputDir("urdf_concave");
  WriteObj(dir / "u.obj", UBlock());
  std::ofstream(dir / "u.urdf") << R"(<robot name="bracket"><link name="u">
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="u.obj"/></geometry></visual>
    <collision><geometry><mesh filename="u.obj"/></geometry></collision></link></robot>)";
  auto model = std::make_shared<RobotModel>(LoadUrdf(dir / "u.urdf"));
  ASSERT_EQ(model->links.at(0).collisions.at(0).shape.type, ShapeType::kCompound);
  SceneDesc s;
  s.name = "notch";
  BodyDesc ball;
  ball.name = "ball";
  ball.shape = Shape::Sphere(0.01);
  ball.mass_kg = 0.05;
  ball.X_WB.translation() = Eigen::Vector3d(0.15, 0.0, 0.3);
  s.bodies.push_back(ball);
  RobotDesc r;
  r.name = "bracket";
  r.model = model;
  s.robots.push_back(r);
  World w(s);
  w.Step(240);
  const Eigen::Vector3d p = w.BodyPose(0).translation();
  EXPECT_NEAR(p.z(), 0.11, 0.005) << "the ball rests at z = " << p.z();
  EXPECT_NEAR(p.x(), 0.15, 0.02);
}

TEST(UrdfTest, BadFilesGiveErrorsNamingTheFile) {
  const auto dir = test::OutputDir("urdf_bad");
  auto expect_error = [](const std::filesystem::path& p, const std::string& needle) {
    try {
      LoadUrdf(p);
      ADD_FAILURE() << "no error for " << p;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(dir / "missing.urdf", "does not exist");
  std::ofstream(dir / "broken.urdf") << "<robot name='x'><link name='a'>";
  expect_error(dir / "broken.urdf", "malformed");
  std::ofstream(dir / "nomesh.urdf") << R"(<robot name="x"><link name="a"><visual><geometry>
    <mesh filename="package://nowhere/gone.stl"/></geometry></visual></link></robot>)";
  expect_error(dir / "nomesh.urdf", "gone.stl");
  std::ofstream(dir / "garbage.obj") << "this is not a mesh\n";
  std::ofstream(dir / "badmesh.urdf") << R"(<robot name="x"><link name="a"><visual><geometry>
    <mesh filename="garbage.obj"/></geometry></visual></link></robot>)";
  expect_error(dir / "badmesh.urdf", "garbage.obj");
}

TEST(MeshTest, MassPropertiesOfABoxAreAnalytic) {
  const TriangleMesh box = Tessellate(Shape::Box(0.1, 0.2, 0.3));
  const MassProperties mp = ComputeMassProperties(box);
  EXPECT_NEAR(mp.volume_m3, 0.006, 1e-9);  // float vertices
  EXPECT_LT(mp.com.norm(), 1e-8);
  EXPECT_NEAR(mp.inertia(0, 0), (0.04 + 0.09) / 12, 1e-9);
  EXPECT_NEAR(mp.inertia(2, 2), (0.01 + 0.04) / 12, 1e-9);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-9);
}

}  // namespace
// Crafted URDFs are refused before they cost: nesting that would overflow the
// XML parser's stack, more links than a robot has.
TEST(UrdfTest, CraftedFilesAreRefusedBeforeTheyCost) {
  const auto dir = test::OutputDir("urdf_crafted");
  const auto refused = [&](const std::string& name, const std::string& xml, const std::string& needle) {
    std::ofstream(dir / name) << xml;
    try {
      LoadUrdf(dir / name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::string deep = "<robot name='deep'><link name='a'/>";
  for (int i = 0; i < 200000; ++i) deep += "<x>";
  for (int i = 0; i < 200000; ++i) deep += "</x>";
  refused("deep.urdf", deep + "</robot>", "nests its elements 200001 deep");
  std::string many = "<robot name='many'><link name='l0'/>";
  for (int i = 1; i <= 10000; ++i) {
    many += "<link name='l" + std::to_string(i) + "'/><joint name='j" + std::to_string(i) + "' type='fixed'><parent link='l" +
            std::to_string(i - 1) + "'/><child link='l" + std::to_string(i) + "'/></joint>";
  }
  refused("many.urdf", many + "</robot>", "10001 links (at most 10000)");
}

// The importer runs in its own process: a file that sends assimp's PLY parser
// into an endless loop (found by fuzz_mesh) is refused when its time is up,
// and a mesh with a vertex that is not finite is refused naming the vertex.
TEST(MeshTest, AFileThatHangsTheImporterOrHoldsNaNIsRefused) {
  ::setenv("PACSTUDIO_READ_TIMEOUT_S", "2", 1);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    LoadMesh(std::filesystem::path(PACSTUDIO_TEST_SOURCE_DIR) / "core/scene/files/importer_hangs.ply");
    ADD_FAILURE() << "the file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("importer_hangs.ply: the importer did not finish within 2 s"), std::string::npos) << e.what();
  }
  ::unsetenv("PACSTUDIO_READ_TIMEOUT_S");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << "the limit did not stop the import";
  const auto dir = test::OutputDir("mesh_crafted");
  std::ofstream(dir / "inf.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1e999\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  try {
    LoadMesh(dir / "inf.obj");
    ADD_FAILURE() << "an infinite vertex was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inf.obj: vertex"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is not finite"), std::string::npos) << e.what();
  }
  try {
    LoadMesh("/dev/zero");
    ADD_FAILURE() << "/dev/zero was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  // Points that are not finite have no hull (Bullet's loops forever on them).
  EXPECT_EQ(ConvexHullMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::nanf("")}}).num_triangles(), 0u);
}

}  // namespace pac
