#pragma once
// The kill tests' tools: the real binary started in the background, killed
// with SIGKILL when a condition holds, or at a commit through the fault
// PACSTUDIO_FAULT_KILL_BEFORE_RENAME (docs/TESTING.md).
#include <gtest/gtest.h>

#include "tests/support/test_paths.h"

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <vector>

extern char** environ;

namespace pac::test {

// Starts `pacstudio ARGS` with this process's environment, `env` added
// ("NAME=VALUE" each, replacing a variable of that name), stdout to
// /dev/null and stderr appended to `log`. Returns its pid.
inline pid_t Spawn(const std::vector<std::string>& args, const std::filesystem::path& log, const std::vector<std::string>& env = {}) {
  std::vector<char*> argv{const_cast<char*>(PacstudioBinary().c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string v(*e);
    bool replaced = false;
    for (const auto& n : env) replaced = replaced || v.rfind(n.substr(0, n.find('=') + 1), 0) == 0;
    if (!replaced && v.rfind("PACSTUDIO_FAULT_KILL_BEFORE_RENAME=", 0) != 0) env_strings.push_back(v);
  }
  for (const auto& n : env) env_strings.push_back(n);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, PacstudioBinary().c_str(), &actions, nullptr, argv.data(), envp.data()), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Starts the binary, waits until `ready` says so (checked every 20 ms; at
// most `limit`, a net against a hang), and SIGKILLs it. Returns true if it
// was killed, false if it ended first (or the limit passed).
inline bool KillWhen(const std::vector<std::string>& args, const std::filesystem::path& log, const std::function<bool()>& ready,
                     std::chrono::seconds limit = std::chrono::seconds(1800), const std::vector<std::string>& env = {}) {
  const pid_t pid = Spawn(args, log, env);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool ok = true;
  while (true) {
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    if (ready()) break;
    if (std::chrono::steady_clock::now() - t0 > limit) {
      ok = false;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return ok;
}

// Runs the binary with the fault PACSTUDIO_FAULT_KILL_BEFORE_RENAME=`fault`:
// whether it died by SIGKILL there (false: it ended otherwise).
inline bool KilledAt(const std::vector<std::string>& args, const std::filesystem::path& log, const std::string& fault) {
  std::ofstream(log, std::ios::app) << "=== to be killed before the rename of " << fault << "\n";
  const pid_t pid = Spawn(args, log, {"PACSTUDIO_FAULT_KILL_BEFORE_RENAME=" + fault});
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

// A log file's text.
inline std::string SlurpFile(const std::filesystem::path& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace pac::test
