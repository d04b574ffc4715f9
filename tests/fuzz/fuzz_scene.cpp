// libFuzzer target: a scene file (JSON: bodies, cameras, world settings) as
// `--scene FILE` takes it, then built into a Bullet world and stepped.
#include "core/scene/scene.h"
#include "core/sim/world.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("scene.json", data, size);
  pac::fuzz::Try([&] {
    const pac::SceneDesc scene = pac::LoadScene(file.string());
    pac::World world(scene);
    for (int k = 0; k < 10; ++k) world.Step();
  });
  return 0;
}
