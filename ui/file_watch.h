#pragma once
// Whether a file was written since the last look: the panels reload the
// curves of a folder that a job (theirs, or train-prior and train-posterior
// in a terminal) is writing.
#include <filesystem>
#include <string>

namespace pac {

class FileWatch {
 public:
  // True when `path` differs from the last call's or its modification time changed (false while it does not exist).
  bool Changed(const std::filesystem::path& path) {
    std::error_code ec;
    const auto stamp = std::filesystem::last_write_time(path, ec);
    if (ec) {
      path_.clear();
      return false;
    }
    if (path.string() == path_ && stamp == stamp_) return false;
    path_ = path.string();
    stamp_ = stamp;
    return true;
  }

 private:
  std::string path_;
  std::filesystem::file_time_type stamp_{};
};

}  // namespace pac
