#include "core/util/assets.h"
#include "core/util/error.h"
#include "core/util/log.h"

#include <cstdlib>
#include <mutex>
#include <string>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pac {

std::filesystem::path InstalledAssetDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path().parent_path() / "share" / "pacstudio" / "assets";
}

std::filesystem::path AssetDir() {
  std::filesystem::path dir;
  std::string why;
  if (const char* env = std::getenv("PACSTUDIO_ASSETS"); env != nullptr && *env != '\0') {
    dir = env;
    why = "PACSTUDIO_ASSETS";
  } else if (const auto installed = InstalledAssetDir(); !installed.empty() && std::filesystem::is_directory(installed)) {
    dir = installed;
    why = "installed beside the binary";
  } else {
    dir = PACSTUDIO_ASSET_DIR;
    why = "the source tree's, built in";
  }
  static std::once_flag said;
  std::call_once(said, [&] { LogDebug("assets: " + dir.string() + " (" + why + ")"); });
  if (!std::filesystem::is_directory(dir)) {
    throw ResourceError("asset folder " + dir.string() + " (" + why +
                        ") does not exist (set PACSTUDIO_ASSETS to the repository's assets/ folder, or install pacstudio)");
  }
  return dir;
}

std::filesystem::path AssetPath(const std::filesystem::path& relative) {
  auto path = AssetDir() / relative;
  if (!std::filesystem::exists(path)) {
    throw ResourceError("asset " + path.string() + " does not exist");
  }
  return path;
}

std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace pac
