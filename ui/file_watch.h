#pragma once
// Whether a file was written since the last look: the panels reload the
// curves of a folder that a job (theirs, or train-prior and train-posterior
// in a terminal) is writing.
#include <filesystem>
#include <string>

namespace pac {

class FileWatch {
 public:
  // True when `path` differs from the last call's, or its modification time
  // changed, or it appeared or disappeared since.
  bool Changed(const std::filesystem::path& path) {
    std::error_code ec;
    const auto stamp = std::filesystem::last_write_time(path, ec);
    const bool exists = !ec;
    if (path.string() == path_ && exists == exists_ && (!exists || stamp == stamp_)) return false;
    path_ = path.string();
    exists_ = exists;
    stamp_ = exists ? stamp : std::filesystem::file_time_type{};
    return true;
  }

 private:
  std::string path_;
  bool exists_ = false;
  std::filesystem::file_time_type stamp_{};
};

}  // namespace pac
