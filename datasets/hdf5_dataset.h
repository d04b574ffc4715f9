#pragma once
// Demonstration datasets as HDF5 files in robomimic's layout, so that users'
// tools (h5py, robomimic) read them:
//   /data                 attrs: total (int), env_args (JSON string: task,
//                         task_config, seed, envs, per_env, source, software,
//                         observation_camera, which training and resuming check;
//                         expert_version for the scripted expert's demos, which resuming checks)
//   /data/demo_<k>        attrs: num_samples, env (JSON: task, seed, index,
//                         params), demo (expert mode or -1), success, info;
//                         a correction also correction (1), takeover_step
//                         (int) and policy (JSON: what was taken over)
//     actions   float32 N x A        rewards  float32 N     dones uint8 N (1 last)
//     states    float32 N x S (the moving bodies' poses, the robots' joints)
//     obs/depth float32 N x H x W x 1, obs/rgb uint8 N x H x W x 3,
//     obs/state float32 N x d        (each where the task observes it)
//   /mask/train, /mask/valid          demo names (optional)
// Images are chunked per frame and deflate-compressed.
//
// Crash safety: an episode is kept in memory while it runs and written only
// when it ends, after which the file is flushed, closed and fsync'ed. A
// killed process loses the episode in flight; the file on disk is only ever
// being changed during the few milliseconds of that write (HDF5 keeps no
// journal, so a kill inside exactly that window could still damage it).
// A new file is made whole under FILE.tmp and linked as FILE, so a kill while
// creating it leaves no FILE at all, only a FILE.tmp the next Create overwrites.
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/render/image.h"
#include "core/tasks/episode.h"
#include "core/tasks/task.h"
#include "core/util/error.h"

namespace pac {

// A bad, foreign or damaged dataset file: the message names it and the problem.
struct DatasetError : InputError {
  using InputError::InputError;
};

struct DemoSummary {
  std::string name;  // demo_<k>
  EnvSpec env;
  int demo = -1;
  int num_samples = 0;
  bool success = false;
  int takeover_step = -1;  // a correction's (DemoRecord::takeover_step); -1 otherwise
  bool correction() const { return takeover_step >= 0; }
};

// Which demos training takes (train-prior --corrections): every one, the
// corrections left out, or the corrections alone.
enum class CorrectionFilter { kInclude, kExclude, kOnly };
// "include", "exclude", "only"; ParseCorrectionFilter throws UsageError for another word.
std::string CorrectionFilterName(CorrectionFilter f);
CorrectionFilter ParseCorrectionFilter(const std::string& word);

class Dataset {
 public:
  // Creates a new file (throws DatasetError if it exists) with env_args,
  // atomically (through FILE.tmp).
  static Dataset Create(const std::filesystem::path& file, const nlohmann::json& env_args);
  // Opens an existing file, checking it (Validate); throws DatasetError.
  static Dataset Open(const std::filesystem::path& file);

  const std::filesystem::path& file() const { return file_; }
  const nlohmann::json& env_args() const { return env_args_; }
  const std::vector<DemoSummary>& demos() const { return demos_; }
  int total_samples() const;

  // Writes one finished episode as the next demo_<k>, then flushes, closes and fsyncs.
  void Append(const DemoRecord& demo);
  // Throws DatasetError naming the demo and the array for one of a shape its
  // reader cannot take or holding a NaN or infinite value.
  DemoRecord Read(const std::string& name) const;
  // The demo names under /mask/<name> (robomimic's filter keys, e.g. train
  // and valid); empty if there is none.
  std::vector<std::string> Mask(const std::string& name) const;
  // Writes /mask/<name> (replacing it); every name must be a demo of the file.
  void SetMask(const std::string& name, const std::vector<std::string>& demos);
  // Removes demos (by name), compacting (masks follow the renumbering): the rest are copied into a new file
  // as demo_0.. in order, fsync'ed, and renamed over this one (a kill leaves
  // either the old file or the new one). Returns how many were removed.
  int Delete(const std::vector<std::string>& names);

 private:
  std::filesystem::path file_;
  nlohmann::json env_args_;
  std::vector<DemoSummary> demos_;
  int next_index_ = 0;
};

// Every problem found in `file` (empty: valid): opens as HDF5, has /data with
// total and env_args, each demo has actions, rewards, dones, states and
// matching lengths, total equals the sum of num_samples. With `contents`,
// every demo is also read as Read reads it: each array of the rank and
// widths its reader needs (actions N x A with A > 0, depth N x H x W x 1
// with H, W > 0, ...), none claiming more than 4 GiB, every float finite,
// every chunk readable. The reading runs isolated (core/util/isolated.h):
// HDF5 1.10 can loop forever or crash on a damaged file (fuzz_dataset found
// both), which then reads as one more problem naming the file.
std::vector<std::string> ValidateDataset(const std::filesystem::path& file, bool contents = false);
// The same checks in this process, for the fuzzer, which must see them.
std::vector<std::string> ValidateDatasetInProcess(const std::filesystem::path& file, bool contents = false);

// A dataset read for training: validated with its contents first (a damaged
// file is refused, DatasetError naming it and its first problem), then split
// into training and validation demos by the file's masks, else by a split
// seeded by `split_seed` (valid_fraction of the demos, at least one, to
// validation), and every demo read. An empty file gives an empty set.
// Corrections (`corrections`): with kInclude they all train (but those the
// file's mask/valid names, which validate) and the split is the one of the
// other demos alone, so that the demos a prior was trained
// and validated on keep their sides when corrections are added; kExclude
// leaves them out; kOnly takes them alone, split as any demos. The set's
// source records the filter (a resumed training must use the same).
DemoSet ReadDemoSet(const std::filesystem::path& file, std::uint64_t split_seed, double valid_fraction,
                    CorrectionFilter corrections = CorrectionFilter::kInclude);

}  // namespace pac
