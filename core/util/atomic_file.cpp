#include "core/util/atomic_file.h"
#include "core/util/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>
#include <regex>
#include <stdexcept>

namespace pac {

void FsyncPath(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

namespace {

// PACSTUDIO_FAULT_KILL_BEFORE_RENAME, parsed at the first commit (a
// malformed value is a usage error there).
struct KillFault {
  std::mutex mu;
  std::optional<std::regex> pattern;  // none: no fault
  int nth = 1;
  int seen = 0;  // guarded by mu

  KillFault() {
    const char* v = std::getenv("PACSTUDIO_FAULT_KILL_BEFORE_RENAME");
    if (v == nullptr || *v == '\0') return;
    std::string re = v;
    const auto hash = re.rfind('#');
    if (hash != std::string::npos) {
      try {
        nth = std::stoi(re.substr(hash + 1));
      } catch (const std::exception&) {
        nth = 0;
      }
      if (nth < 1) throw UsageError("PACSTUDIO_FAULT_KILL_BEFORE_RENAME: '" + re.substr(hash + 1) + "' after # is not a count from 1");
      re.resize(hash);
    }
    try {
      pattern.emplace(re, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw UsageError("PACSTUDIO_FAULT_KILL_BEFORE_RENAME: '" + re + "' is not a regular expression: " + e.what());
    }
  }
};

}  // namespace

void MaybeKillBeforeRename(const std::filesystem::path& file) {
  static KillFault fault;
  if (!fault.pattern) return;
  std::lock_guard lock(fault.mu);
  if (std::regex_search(file.string(), *fault.pattern) && ++fault.seen == fault.nth) std::raise(SIGKILL);
}

void WriteFileAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write) {
  WriteFileAtomically(file, file.string() + ".tmp", write);
}

void WriteFileAtomically(const std::filesystem::path& file, const std::filesystem::path& tmp,
                         const std::function<void(const std::filesystem::path&)>& write) {
  write(tmp);
  FsyncPath(tmp);
  MaybeKillBeforeRename(file);
  std::filesystem::rename(tmp, file);
  FsyncPath(file.has_parent_path() ? file.parent_path() : std::filesystem::path("."));
}

void WriteTextAtomically(const std::filesystem::path& file, const std::string& text) {
  WriteFileAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw ResourceError("cannot write " + tmp.string());
  });
}

void WriteJsonAtomically(const std::filesystem::path& file, const nlohmann::json& j, int indent) {
  WriteTextAtomically(file, j.dump(indent) + "\n");
}

}  // namespace pac
