#pragma once
// Locating the asset folder (shaders, scene configs, robots) at run time.
#include <filesystem>

namespace pac {

// The asset folder: $PACSTUDIO_ASSETS if set, else the source tree's assets/
// folder compiled in by CMake. Throws std::runtime_error naming the path if
// it does not exist.
std::filesystem::path AssetDir();

// AssetDir() / relative, checked to exist (the error names the file).
std::filesystem::path AssetPath(const std::filesystem::path& relative);

// The whole content of a text file; the error names the file.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace pac
