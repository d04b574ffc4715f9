#pragma once
// Locating the asset folder (shaders, scene configs, robots) at run time.
#include <filesystem>

namespace pac {

// The asset folder: $PACSTUDIO_ASSETS if set; else, for an installed
// binary, PREFIX/share/pacstudio/assets beside PREFIX/bin/pacstudio (found
// from /proc/self/exe, so a moved prefix still works); else the source
// tree's assets/ folder compiled in by CMake. The first call logs which (a
// debug line: --log-level debug). Throws ResourceError naming the path if
// it does not exist.
std::filesystem::path AssetDir();
// PREFIX/share/pacstudio/assets for the running binary (empty if /proc/self/exe cannot be read).
std::filesystem::path InstalledAssetDir();

// AssetDir() / relative, checked to exist (the error names the file).
std::filesystem::path AssetPath(const std::filesystem::path& relative);

// The whole content of a text file; the error names the file.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace pac
