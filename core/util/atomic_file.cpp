#include "core/util/atomic_file.h"
#include "core/util/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace pac {

void FsyncPath(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void WriteFileAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  write(tmp);
  FsyncPath(tmp);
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
