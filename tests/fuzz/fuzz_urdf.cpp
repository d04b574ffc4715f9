// libFuzzer target: a robot description (URDF) as a user brings it, through
// the loader and into a Bullet world for a few steps, as `inspect` takes it.
#include <cstdlib>

#include "core/robot/robot_model.h"
#include "core/sim/world.h"
#include "tests/fuzz/fuzz_support.h"

// A mesh beside the URDF, for the corpus's links that name "box.obj".
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static const char kBox[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  (void)pac::fuzz::WriteInput("box.obj", reinterpret_cast<const std::uint8_t*>(kBox), sizeof kBox - 1);
  ::setenv("PACSTUDIO_READ_TIMEOUT_S", "3", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("robot.urdf", data, size);
  pac::fuzz::Try([&] {
    auto model = std::make_shared<pac::RobotModel>(pac::LoadUrdf(file));
    pac::SceneDesc scene;
    scene.name = "fuzz";
    pac::RobotDesc robot;
    robot.name = model->name;
    robot.model = model;
    scene.robots.push_back(robot);
    pac::World world(scene);
    for (int k = 0; k < 10; ++k) world.Step();
    (void)world.JointPositions(0);
  });
  return 0;
}
