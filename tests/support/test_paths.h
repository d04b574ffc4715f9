#pragma once
// Paths CMake injects into the tests, and a helper to run the real binary.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace pac::test {

inline std::filesystem::path OutputDir(const std::string& name) {
  auto dir = std::filesystem::path(PACSTUDIO_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `pacstudio ARGS` through the shell with `env` prefixed (e.g. "env -u DISPLAY").
inline CommandResult RunPacstudio(const std::string& args, const std::string& env = "") {
  const auto dir = std::filesystem::temp_directory_path();
  static int counter = 0;  // unique per process and call: tests run in parallel processes
  const auto tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const auto out = dir / ("pacstudio-test-" + tag + ".out");
  const auto err = dir / ("pacstudio-test-" + tag + ".err");
  const std::string cmd = env + " '" + std::string(PACSTUDIO_BINARY) + "' " + args + " >'" + out.string() + "' 2>'" +
                          err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  CommandResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace pac::test
