// libFuzzer target: a posterior folder's posterior.json, as a run that
// resumes reads it, and its history as the studio and the report draw it.
#include "core/pacbayes/nes.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = pac::fuzz::ScratchDir() / "posterior";
  std::filesystem::create_directories(dir);
  (void)pac::fuzz::WriteInput("posterior/posterior.json", data, size);
  pac::fuzz::Try([&] {
    (void)pac::NesTrainer::History(pac::NesTrainer::Read(dir));
  });
  pac::fuzz::Try([&] {
    pac::NesConfig config;
    config.n_envs = 10;
    pac::NesTrainer trainer(2, config, dir);
    (void)trainer;
  });
  return 0;
}
