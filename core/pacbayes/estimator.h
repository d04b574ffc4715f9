#pragma once
// The sample convergence step (docs/PACBAYES.md): which rollouts estimate the
// posterior's empirical cost C_S(P) on the N training environments, and how
// many samples the Chernoff bound may count.
// - independent (the default): a fresh z ~ P for every rollout, m per
//   environment: N m independent costs, so C_bar = kl^-1(C_hat || ln(2/delta') / (N m)).
// - paper: L policies z_1..z_L ~ P, each rolled out in all N environments:
//   N L rollouts, but only L independent policy costs: ln(2/delta') / L.
// Rollout k is a function of (plan, posterior, seed, k) alone, so a long
// estimate can stop and resume anywhere.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "core/pacbayes/nes.h"

namespace pac {

enum class Estimator { kIndependent, kPaper };
const char* EstimatorName(Estimator e);      // "independent", "paper"
Estimator ParseEstimator(const std::string& name);  // throws BoundError naming the choices

struct EstimatorPlan {
  Estimator estimator = Estimator::kIndependent;
  long long n_envs = 0;   // N
  long long samples = 0;  // m rollouts per environment (independent) or L policies (paper)
  std::uint64_t seed = 0;
  long long rollouts() const { return n_envs * samples; }
  // The sample count behind C_hat in the Chernoff bound: N m, or L.
  long long bound_samples() const { return estimator == Estimator::kIndependent ? n_envs * samples : samples; }
  // Rollout k of rollouts(): its environment and latent z = mu + sigma * eps.
  CostQuery Query(long long k, const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) const;
};

}  // namespace pac
