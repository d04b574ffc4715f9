#pragma once
// What every libFuzzer target of pacstudio shares (scripts/fuzz builds them).
// The loaders take paths, as a user's files come: the fuzzer's bytes are
// written to a file of this process first. An input is allowed to be refused
// with one of pacstudio's errors (UsageError, InputError, ResourceError);
// anything else (a signal, a sanitizer finding, a hang past -timeout, an
// exception of another type, an InternalError) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/util/error.h"

namespace pac::fuzz {

// A scratch folder of this process, made once.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("pacstudio-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes the bytes to ScratchDir()/name and returns the path.
inline std::filesystem::path WriteInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const auto path = ScratchDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Runs `f`; a refusal by a pacstudio error is a fine outcome, with a message
// that must say something. Anything else escapes to libFuzzer as a crash.
template <class F>
void Try(F&& f) {
  try {
    f();
  } catch (const InternalError&) {
    throw;
  } catch (const Error& e) {
    if (std::string(e.what()).empty()) {
      std::fprintf(stderr, "fuzz: an error without a message\n");
      std::abort();
    }
  }
}

}  // namespace pac::fuzz
