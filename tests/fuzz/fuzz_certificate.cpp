// libFuzzer target: a certificate.json as `verify` and the studio read it,
// and the recomputation of its bounds from its counts.
#include "core/pacbayes/bounds.h"
#include "core/pacbayes/certificate.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = pac::fuzz::WriteInput("certificate.json", data, size);
  pac::fuzz::Try([&] {
    const pac::Certificate c = pac::Certificate::Read(file);
    (void)pac::Recompute(c);
    (void)c.ToJson();
  });
  return 0;
}
