#pragma once
// Paths CMake injects into the tests, and a helper to run the real binary.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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

// The pacstudio binary the tests start: this build's, or the one that
// PACSTUDIO_TEST_BINARY names (scripts/test --sanitize --only runs a layer's
// tests under the sanitizers with the regular build's binary for the verbs
// they start, when the sanitizer build's is not built).
inline const std::string& PacstudioBinary() {
  static const std::string binary = [] {
    const char* e = std::getenv("PACSTUDIO_TEST_BINARY");
    return std::string(e != nullptr && *e != '\0' ? e : PACSTUDIO_BINARY);
  }();
  return binary;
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
  const std::string cmd = env + " '" + PacstudioBinary() + "' " + args + " >'" + out.string() + "' 2>'" +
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

// A JSON file the binary wrote.
inline nlohmann::json ReadJson(const std::filesystem::path& file) {
  std::ifstream in(file);
  nlohmann::json j;
  in >> j;
  return j;
}

// A small prior trained as a user would: `collect --expert` on environments
// 0..1 (2 demos each) into DIR/demos.hdf5, then `train-prior` into DIR/prior.
// Returns DIR/prior, or an empty path (and a message in `error`) if a step failed.
inline std::filesystem::path TrainSmallPrior(const std::filesystem::path& dir, const std::string& task, int epochs, std::string* error) {
  const auto demos = dir / "demos.hdf5", prior = dir / "prior";
  auto r = RunPacstudio("collect --task " + task + " --expert --envs 0:2 --per-env 2 --out '" + demos.string() + "'", "env -u DISPLAY");
  if (r.exit_code == 0) {
    r = RunPacstudio("train-prior --dataset '" + demos.string() + "' --out '" + prior.string() + "' --epochs " + std::to_string(epochs), "env -u DISPLAY");
  }
  if (r.exit_code != 0) {
    *error = r.err;
    return {};
  }
  return prior;
}

// The smoke preset's run of grasp, push-easy and nav that
// PipelineTest.SmokeRunOfAllTasksWritesAWellFormedReportWithValidBounds
// makes: a ctest fixture (tests/CMakeLists.txt), so that the pipeline's other
// tests compare with it and start from its folders instead of running the
// same stages again. They read it and never write there. Empty, with *why
// set, when that run is not complete (its test failed, or was not run: the
// fixture runs it first under ctest, not when the binary is run by hand).
inline std::filesystem::path SmokeRunFolder(std::string* why) {
  const auto dir = std::filesystem::path(PACSTUDIO_TEST_OUTPUT_DIR) / "pipeline_all";
  for (const char* task : {"grasp", "push-easy", "nav"}) {
    if (!std::filesystem::exists(dir / task / "eval.done")) {
      *why = (dir / task / "eval.done").string() + " is missing: the smoke run (ctest's fixture pipeline_smoke) did not finish " + task;
      return {};
    }
  }
  return dir;
}

// A task's entry in a pipeline's results.json (null when it has none).
inline nlohmann::json TaskResults(const nlohmann::json& results, const std::string& task) {
  for (const auto& t : results.at("tasks")) {
    if (t.at("task") == task) return t;
  }
  return nullptr;
}

}  // namespace pac::test
