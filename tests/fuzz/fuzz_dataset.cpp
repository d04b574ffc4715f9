// libFuzzer target: an HDF5 demonstration dataset as `dataset validate` and
// `train-prior` read it: opened, its summary listed, every demo read.
#include "datasets/hdf5_dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("demos.hdf5", data, size);
  pac::fuzz::Try([&] { (void)pac::ValidateDatasetInProcess(file, true); });
  return 0;
}
