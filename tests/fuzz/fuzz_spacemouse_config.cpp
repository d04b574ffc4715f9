// libFuzzer target: a SpaceMouse settings file (`--spacemouse-config FILE`)
// and the command it makes of a full deflection on every axis.
#include "devices/spacemouse.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("spacemouse.json", data, size);
  pac::fuzz::Try([&] {
    const pac::SpaceMouseConfig c = pac::SpaceMouseConfig::Load(file);
    for (const int v : {-350, -1, 0, 1, 350, 100000}) (void)pac::SpaceMouseCommand({v, v, v, v, v, v}, c);
  });
  return 0;
}
