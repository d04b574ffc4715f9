#pragma once
// The cVAE prior over policies (the paper's appendix A5; docs/LEARNING.md): for each
// task an encoder q_phi(z | o_1:T, a_1:T) and a decoder pi_theta(o, z), the
// policy. Trained on a dataset's demonstrations; checkpoints are the weights
// plus JSON metadata and load back to outputs equal to the bit. libtorch
// stays inside core/learn's .cpp files: nothing here includes it.
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/tasks/episode.h"
#include "core/tasks/task.h"
#include "core/util/error.h"

namespace pac {

// Training a prior went wrong because of an input (a dataset of another task,
// an empty one, a checkpoint of another architecture): the message names the file.
struct PriorError : InputError {
  using InputError::InputError;
};

// The architecture of a task's cVAE (docs/LEARNING.md).
struct PriorArch {
  std::string task;
  int latent_dim = 10;
  int image_size = 128;      // the square image the networks see
  int image_channels = 1;    // depth (1), or depth and RGB (4)
  int state_dim = 0;         // low-dimensional observation (push: x, y and the 5-step history)
  int action_dim = 4;        // the environment's action
  int net_action_dim = 5;    // the network's (grasp: x, y, z, sin 2yaw, cos 2yaw; nav: 4 scores)
  bool sequence = false;     // the encoder runs an LSTM over the demo's steps
  int window = 1;            // steps the encoder sees: 1 (grasp), 3 (nav), 0 = the whole demo (push)
  std::string loss;          // "l1+0.1l2", "l1+3l2", "cross-entropy"
  // The image networks: one branch per group of channels (nav: depth, then
  // RGB), each convolutions "width x kernel / stride" then a spatial softmax,
  // e.g. "1:16x5/2,32x3/2,32x3". The encoder and the decoder each have their own.
  std::vector<std::string> image_branches;
  std::vector<int> decoder_hidden;  // the decoder MLP's widths
  // How the network codes the environment's actions: the task's
  // (Task::action_coding), not written to prior.json, whose arch stays as
  // older checkpoints have it.
  ActionCoding coding;
  nlohmann::json ToJson() const;
  static PriorArch FromJson(const nlohmann::json& j);
};
// The task's architecture (Task::prior_architecture); throws PriorError for an unknown task.
PriorArch PriorArchFor(const std::string& task);

// Whether a prior of architecture `prior` can be deployed on `task`, another
// task than the one its demonstrations came from (push-easy demonstrations,
// push-hard deployment): the task's observations (camera, image, state) and
// actions (their coding and widths) must be those the prior's networks were
// built for. Throws PriorError naming both tasks and what differs.
void RequireDeployable(const PriorArch& prior, const std::string& task);

struct PriorTrainingConfig {
  int epochs = 200;
  int batch_size = 32;          // samples (grasp) or demos (push, nav windows)
  double learning_rate = 1e-3;  // AdamW, the paper's (docs/LEARNING.md)
  double weight_decay = 1e-5;
  // The learning rate falls along a half cosine from learning_rate to
  // final_lr_fraction x learning_rate over the epochs (1: constant).
  double final_lr_fraction = 1.0;
  double kl_weight = 0.3;       // lambda (docs/LEARNING.md: grasp's sweep)
  int kl_anneal_epochs = 50;    // lambda ramps from 0 over these epochs
  std::uint64_t seed = 0;
  double valid_fraction = 0.1;  // when the dataset has no mask/valid
  int threads = 0;              // torch's CPU threads: 0 all cores (the studio uses 1, leaving the GUI a core)
  // Grasp: every training sample is turned by a fresh random angle about the
  // task camera's vertical axis, image and grasp together (RotateGraspExample;
  // docs/LEARNING.md). The other tasks have no such symmetry: for them it is
  // off, whatever this says, and the checkpoint records it so.
  bool rotate_augment = true;
  // Fine-tuning (train-prior --from, the studio's retraining on corrections):
  // a train-prior folder whose weights and normalisation the training starts
  // from, instead of fresh ones. The optimiser starts afresh and the epochs
  // count from 0; prior.json records the folder and its weights' hash as
  // fine_tuned_from, and resuming must name the same. Empty: from scratch.
  std::filesystem::path init_from;
  nlohmann::json ToJson() const;
};

struct EpochStats {
  int epoch = 0;                // 1-based, the epoch just finished
  double reconstruction = 0.0;  // training loss terms, per sample
  double kl = 0.0;
  double valid_reconstruction = 0.0;  // with z the encoder's mean
  double samples_per_second = 0.0;
  double seconds = 0.0;
};

// The epochs a checkpoint folder's prior.json records (empty when it has none). Throws PriorError naming a file that does not parse.
std::vector<EpochStats> ReadPriorHistory(const std::filesystem::path& dir);
// Where a checkpoint folder's demonstrations were recorded (imported meshes, a
// room file), from its prior.json alone, without loading the weights. Throws
// PriorError naming the file when it is missing or does not parse.
TaskOptions ReadPriorTaskOptions(const std::filesystem::path& dir);

class PriorPolicy;

// Grasp's rotation augmentation, the one training applies: the overhead depth
// image and the grasp (x, y, z, yaw) of the scene turned by theta (radians,
// counter-clockwise seen from above) about the task camera's vertical axis
// (kTaskCameraAxisX/Y). Exact for the camera looking straight down at a flat
// table, up to the image's interpolation; the yaw comes back in [-pi/2, pi/2).
void RotateGraspExample(DepthImage& depth, Eigen::VectorXd& action, double theta);

// A training job. The same code runs in the foreground (train-prior) and in
// the studio's background thread: RunEpoch does one epoch and writes the
// checkpoint; a job made on a folder with a checkpoint resumes after its last
// epoch, and (each epoch's randomness being derived from the seed and the
// epoch) finishes with the weights an uninterrupted run has. The demos come
// in memory (datasets/' ReadDemoSet reads a file into them, split by the
// config's seed and valid_fraction); a checkpoint folder holds one set's
// training: resuming on another (by its source's hash) is refused.
class PriorTrainer {
 public:
  PriorTrainer(const DemoSet& demos, const std::filesystem::path& out_dir, const PriorTrainingConfig& config);
  ~PriorTrainer();
  PriorTrainer(const PriorTrainer&) = delete;
  PriorTrainer& operator=(const PriorTrainer&) = delete;

  const PriorArch& arch() const;
  int epoch() const;  // epochs done
  int epochs() const;
  bool done() const { return epoch() >= epochs(); }
  std::size_t train_samples() const;
  std::size_t valid_samples() const;
  const std::vector<EpochStats>& history() const;
  // The decoder as it is now (a copy of the weights), as a policy.
  PriorPolicy policy() const;
  // One epoch; `cancel` is checked between batches (a cancelled epoch is not
  // written: the job resumes from the last finished one). False if cancelled.
  bool RunEpoch(const std::atomic<bool>* cancel = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Torch's CPU threads for this process (the rollout workers use one each).
void SetTorchThreads(int threads);

// The latent of episode `index` of stream `seed` when a prior is rolled out:
// z ~ N(0, I), seeded by (seed, index), so the same command gives the same
// latents (rollout --policy prior, the studio's evaluation).
Eigen::VectorXd EpisodeLatent(std::uint64_t seed, std::int64_t index, int dim);

// A trained decoder with a fixed latent: a policy for rollouts.
class PriorPolicy {
 public:
  // Reads DIR/prior.json and DIR/prior.pt; throws PriorError naming the file.
  static PriorPolicy Load(const std::filesystem::path& dir);
  PriorPolicy(PriorPolicy&&) noexcept;
  friend class PriorTrainer;
  PriorPolicy& operator=(PriorPolicy&&) noexcept;
  ~PriorPolicy();

  const PriorArch& arch() const;
  const nlohmann::json& metadata() const;
  // The task options its demonstrations were recorded with (imported meshes,
  // a room file): the environments its rollouts should run in.
  TaskOptions task_options() const;
  // Weights in the decoder (the policy's CNN and MLP; the paper's push decoder has about 20k).
  std::int64_t decoder_parameters() const;
  // The action for observation o with latent z (arch().latent_dim).
  Eigen::VectorXd Act(const Observation& o, const Eigen::VectorXd& z) const;
  // Many at once (one forward pass): actions for observations[i] with zs[i].
  std::vector<Eigen::VectorXd> ActBatch(const std::vector<const Observation*>& observations,
                                        const std::vector<Eigen::VectorXd>& zs) const;

  // The decoder as a TorchScript module that other programs load
  // (torch.jit.load in Python, torch::jit::load in C++) without pacstudio:
  // forward(observation, z) takes a Dict[str, Tensor] with a dataset's
  // observation keys ("depth": H x W metres, "rgb": H x W x 3 uint8,
  // "state") and the latent, and returns the environment's action as Act
  // does (normalisation, box filter and action coding included; float64);
  // sample_z(eps) = mu + sigma * eps for the posterior N(mu, sigma^2) given
  // here; attributes task and latent_dim. Throws PriorError naming the file.
  void ExportTorchScript(const std::filesystem::path& file, const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) const;

 private:
  struct Impl;
  explicit PriorPolicy(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pac
