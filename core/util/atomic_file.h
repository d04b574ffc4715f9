#pragma once
// Files that are either the old version or the new one, never half of each:
// written to FILE.tmp, then renamed over FILE (a killed process loses at most
// the write in flight). Checkpoints and progress files go through here.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace pac {

// `write` fills the temporary path it is given.
void WriteFileAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path& tmp)>& write);
void WriteJsonAtomically(const std::filesystem::path& file, const nlohmann::json& j, int indent = 2);
void WriteTextAtomically(const std::filesystem::path& file, const std::string& text);

}  // namespace pac
