// libFuzzer target: a mesh file as a grasp object or a robot link brings it
// (OBJ, STL, DAE, glTF, PLY, OFF through assimp), its mass properties and our
// convex decomposition. The first byte picks the format; the rest is the file.
#include <array>
#include <cstdlib>

#include "core/scene/decompose.h"
#include "core/scene/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

// A hanging import ends as an error well within libFuzzer's -timeout of
// 10 s, which an input may spend twice (libFuzzer reruns one whose mallocs
// and frees differ, to look for a leak): 3 s each, on a loaded machine, once
// passed it.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("PACSTUDIO_READ_TIMEOUT_S", "2", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static constexpr std::array<const char*, 6> kExtensions{"obj", "stl", "dae", "gltf", "ply", "off"};
  const auto file = pac::fuzz::WriteInput(std::string("mesh.") + kExtensions[data[0] % kExtensions.size()], data + 1, size - 1);
  pac::fuzz::Try([&] {
    const auto mesh = pac::LoadMesh(file);
    (void)pac::ComputeMassProperties(*mesh);
    (void)pac::CollisionForMesh(mesh, file.string());
  });
  return 0;
}
