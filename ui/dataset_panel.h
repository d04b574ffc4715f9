#pragma once
// The Dataset panel (GUI thread): a dataset's demos with task, environment,
// length, success, train/valid mark and a thumbnail of the first
// observation; replay one in the viewport (its actions re-simulated from its
// stored environment, the stored observations beside the re-rendered ones);
// delete demos (the file is compacted) and mark them train or valid.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "core/tasks/task_runner.h"
#include "datasets/hdf5_dataset.h"
#include "ui/gl_texture.h"

namespace pac {

class DatasetPanel {
 public:
  explicit DatasetPanel(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }  // empty: the recording file

  // `file_in_use`: the recording panel writes this file now (no edits then);
  // `version`: bumped by whoever changed the file (it is read again).
  void Draw(TaskRunner& runner, const TaskSnapshot& snap, const std::string& recording_file, bool file_in_use,
            std::uint64_t version);
  // Replays demo `index` of the open file (tests and the command line).
  void Replay(TaskRunner& runner, int index);
  // The demo being replayed (its stored observations), or null.
  const DemoRecord* replaying(const TaskSnapshot& snap) const;

 private:
  void Load();
  void Thumbnail(const DemoSummary& d);

  std::string file_;
  std::optional<Dataset> data_;
  std::string error_;
  std::set<std::string> train_, valid_;
  int selected_ = -1;
  std::map<std::string, std::unique_ptr<GlTexture>> thumbs_;
  std::unique_ptr<DemoRecord> replay_;
  std::uint64_t loaded_version_ = ~0ull;
  std::filesystem::file_time_type loaded_mtime_{};
  int pending_replay_ = -1;
};

}  // namespace pac
