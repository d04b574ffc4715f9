#include "core/util/assets.h"
#include "core/util/error.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pac {

std::filesystem::path AssetDir() {
  std::filesystem::path dir;
  if (const char* env = std::getenv("PACSTUDIO_ASSETS"); env != nullptr && *env != '\0') {
    dir = env;
  } else {
    dir = PACSTUDIO_ASSET_DIR;
  }
  if (!std::filesystem::is_directory(dir)) {
    throw ResourceError("asset folder " + dir.string() +
                             " does not exist (set PACSTUDIO_ASSETS to the repository's assets/ folder)");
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
