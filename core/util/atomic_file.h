#pragma once
// Files that are either the old version or the new one, never half of each:
// written to FILE.tmp, then renamed over FILE (a killed process loses at most
// the write in flight). Checkpoints and progress files go through here.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace pac {

// Flushes a file's (or a folder's) contents to the disk: what a rename that
// must survive a power cut needs before it (the file) and after it (its folder).
void FsyncPath(const std::filesystem::path& path);

// `write` fills the temporary path it is given; the file is fsync'ed before
// the rename and its folder after it, so a power cut leaves the old file or
// the new one, whole.
void WriteFileAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path& tmp)>& write);
// The same with the temporary path chosen by the caller (a figure's
// NAME.tmp.png, whose writer picks the format by the extension).
void WriteFileAtomically(const std::filesystem::path& file, const std::filesystem::path& tmp,
                         const std::function<void(const std::filesystem::path& tmp)>& write);

// The kill tests' fault: with PACSTUDIO_FAULT_KILL_BEFORE_RENAME=RE[#K] set,
// the K-th (default first) atomic write whose file's path matches the
// regular expression RE (ECMAScript, searched) ends the process with
// SIGKILL once its temporary file is whole and flushed, before the rename:
// a kill at the worst moment of a commit, made deterministic. Unset, it
// costs one check of a static. docs/TESTING.md.
void MaybeKillBeforeRename(const std::filesystem::path& file);
void WriteJsonAtomically(const std::filesystem::path& file, const nlohmann::json& j, int indent = 2);
void WriteTextAtomically(const std::filesystem::path& file, const std::string& text);

}  // namespace pac
