#include "core/pacbayes/estimator.h"

#include <cmath>

#include "core/pacbayes/bounds.h"
#include "core/util/rng.h"

namespace pac {

const char* EstimatorName(Estimator e) { return e == Estimator::kIndependent ? "independent" : "paper"; }

Estimator ParseEstimator(const std::string& name) {
  if (name == "independent") return Estimator::kIndependent;
  if (name == "paper") return Estimator::kPaper;
  throw BoundError("unknown estimator '" + name + "' (independent, paper)");
}

CostQuery EstimatorPlan::Query(long long k, const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) const {
  CostQuery q;
  std::uint64_t draw = 0;
  if (estimator == Estimator::kIndependent) {
    q.env = k / samples;  // environment-major: m rollouts of environment 0, then of 1, ...
    draw = static_cast<std::uint64_t>(k);
  } else {
    q.env = k % n_envs;  // policy-major: policy l in every environment, then policy l + 1
    draw = static_cast<std::uint64_t>(k / n_envs);
  }
  Rng rng(DeriveSeed(seed, draw, HashString(estimator == Estimator::kIndependent ? "bound-independent" : "bound-paper")));
  q.z.resize(mu.size());
  for (Eigen::Index d = 0; d < mu.size(); ++d) q.z[d] = mu[d] + std::exp(0.5 * log_var[d]) * rng.Normal();
  return q;
}

}  // namespace pac
