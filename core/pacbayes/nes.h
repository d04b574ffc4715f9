#pragma once
// PAC-Bayes fine-tuning by natural evolution strategies (the paper's
// appendix A1; docs/PACBAYES.md). The posterior P = N(mu, diag
// sigma^2) over the latent starts at the prior N(0, I); each epoch draws, for
// every training environment, eps ~ N(0, I) and rolls out z = mu + sigma eps
// and its antithetic mu - sigma eps; the natural gradient of the Maurer bound
// C_S(P) + sqrt(R) moves psi = (mu, log sigma^2) through Adam. The costs come
// from a callback (rollouts, or a synthetic function in tests), so the
// trainer is pure arithmetic and knows nothing of simulation.
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/util/error.h"

namespace pac {

// A posterior file that does not read or does not fit (the message names it).
struct NesError : InputError {
  using InputError::InputError;
};

struct NesConfig {
  long long n_envs = 500;        // N training environments, indices 0..N-1 of the training stream
  int epochs = 50;
  double lr_mu = 0.1;            // Adam (the paper's)
  double lr_log_var = 0.01;
  double delta = 0.009;          // R's confidence parameter (the paper's)
  bool fitness_shaping = false;  // rank-based utilities instead of centred costs
  std::uint64_t seed = 0;        // the epochs' eps
  nlohmann::json ToJson() const;
  static NesConfig FromJson(const nlohmann::json& j);
};

// One rollout the trainer asks for: environment `env` of the training stream with latent z.
struct CostQuery {
  long long env = 0;
  Eigen::VectorXd z;
};
// Costs in [0, 1] for the queries, in order; may stop early when `cancel`
// is set (then its result is ignored).
using CostFunction = std::function<std::vector<double>(const std::vector<CostQuery>&, const std::atomic<bool>* cancel)>;

struct NesEpochStats {
  int epoch = 0;                // 1-based
  double empirical_cost = 0.0;  // mean cost of the epoch's 2N rollouts (an estimate of C_S(P) at the epoch's start)
  double kl = 0.0, R = 0.0;     // of the posterior the rollouts sampled
  double maurer = 0.0;          // empirical_cost + sqrt(R)
  double lr_mu = 0.0, lr_log_var = 0.0;
  double seconds = 0.0;
  Eigen::VectorXd mu, log_var;  // the posterior the rollouts sampled
  double bound_estimate() const { return 1.0 - maurer; }  // the best epoch is the one with the largest
};

// A posterior.json's metadata with its prior named as certificates name it:
// "prior_hash" is prior.pt's HashHex ("fnv1a64:..."). Files written before
// 2026-12-24 hold the same hash as a number; this turns it into the string,
// so those files still resume and load. Anything else is returned as it is.
nlohmann::json WithHexPriorHash(nlohmann::json metadata);

class NesTrainer {
 public:
  // A new run on `dim` latent dimensions, or the one `out_dir` holds (it
  // resumes after its last finished epoch and continues as if never stopped).
  NesTrainer(int dim, const NesConfig& config, const std::filesystem::path& out_dir, nlohmann::json metadata = {});

  int epoch() const { return epoch_; }
  int epochs() const { return config_.epochs; }
  bool done() const { return epoch_ >= config_.epochs; }
  const NesConfig& config() const { return config_; }
  const Eigen::VectorXd& mu() const { return mu_; }
  const Eigen::VectorXd& log_var() const { return log_var_; }
  const std::vector<NesEpochStats>& history() const { return history_; }
  // The epoch with the best bound estimate (1 - C_hat - sqrt(R)); -1 before the first.
  int best_epoch() const { return best_; }
  const nlohmann::json& metadata() const { return metadata_; }

  // The queries of the next epoch (2N, antithetic pairs), a function of the
  // seed, the epoch and the posterior alone.
  std::vector<CostQuery> EpochQueries() const;
  // One epoch: its rollouts through `cost`, the natural gradient, an Adam
  // step, the checkpoint. False (nothing changed or written) if cancelled.
  bool RunEpoch(const CostFunction& cost, const std::atomic<bool>* cancel = nullptr);

  // Off on every MPI rank but the first: the same arithmetic, one writer of the folder.
  void set_saving(bool on) { saving_ = on; }

  // The posterior a file written by a trainer holds: its best epoch's (mu, log sigma^2).
  static nlohmann::json Read(const std::filesystem::path& out_dir);
  // The epochs a posterior.json records.
  static std::vector<NesEpochStats> History(const nlohmann::json& posterior_file);

 private:
  void Save() const;
  NesConfig config_;
  std::filesystem::path out_;
  nlohmann::json metadata_;
  int dim_ = 0, epoch_ = 0, best_ = -1;
  Eigen::VectorXd mu_, log_var_;
  // Adam's moments for (mu, log sigma^2) and its step count.
  Eigen::VectorXd m_mu_, v_mu_, m_lv_, v_lv_;
  std::vector<NesEpochStats> history_;
  bool saving_ = true;
};

}  // namespace pac
