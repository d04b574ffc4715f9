#pragma once
// The guarantee planner: how many training environments N (with m rollouts
// per environment for the final bound, the independent estimator) a
// posterior of a given KL and empirical rates needs for a target guarantee,
// before hours are spent on them. The arithmetic is ComputeGuarantees',
// inverted by search: the planner holds no second copy of a bound.
//
// The plan assumes what it is told: the KL and the empirical failure rate
// and cost stay as they are at the N it answers (a posterior fine-tuned on
// more environments moves further from its prior only as far as it needs,
// so a KL measured at a smaller N is an estimate, not a promise). The
// answer is the guarantee that those values would certify.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/pacbayes/bounds.h"

namespace pac {

struct PlanInputs {
  double kl = 0.0;                  // KL(P || P0), nats
  double emp_failure = 0.0;         // the rollouts' failure rate
  double emp_cost = 0.0;            // their mean cost (the failure rate where costs_binary)
  bool costs_binary = true;         // the cost is the failure indicator: one statement
  long long samples_per_env = 50;   // m: the final bound's N m rollouts
  double delta = 0.009, delta_prime = 0.001;
};

// What is asked: a guaranteed success of at least `value` (1 - C_bound of the
// failures), or an expected cost of at most `value` (C_bound of the costs).
struct PlanTarget {
  enum class Kind { kSuccess, kCost } kind = Kind::kSuccess;
  double value = 0.9;
  std::string Describe() const;  // "guaranteed success >= 0.9"
};

// The guarantees at N training environments and N m samples (validated:
// throws BoundError for inputs out of their domain).
Guarantees GuaranteesAt(const PlanInputs& in, long long n_envs);
bool Reaches(const Guarantees& g, const PlanTarget& target);

struct PlanAnswer {
  bool reachable = false;   // some N up to max_n reaches the target
  long long n_envs = 0;     // the smallest such N (reachable), else max_n
  Guarantees at;            // the guarantees at n_envs
  // The best any N approaches (N to infinity: the bound tends to the
  // empirical rate): 1 - emp_failure for a success target, emp_cost for a
  // cost target. A target at or beyond it is reached at no N.
  double limit = 0.0;
  bool beyond_limit = false;
  long long max_n = 0;
  nlohmann::json ToJson() const;
};

// The smallest N in [1, max_n] whose guarantees reach the target (the bound
// falls monotonically with N: bisection), or why none does. Throws
// BoundError for inputs out of their domain or a target outside (0, 1).
PlanAnswer PlanEnvironments(const PlanInputs& in, const PlanTarget& target, long long max_n = 1000000000LL);

// 1 - C_bound (success) and C_bound (cost) against N on a logarithmic grid
// from `from` to `to` (about `points` values, each an integer N): the curve
// the planner draws.
struct PlanPoint {
  long long n_envs = 0;
  double guaranteed_success = 0.0, cost_bound = 0.0;
};
std::vector<PlanPoint> PlanCurve(const PlanInputs& in, long long from, long long to, int points = 60);

// What a plan costs in rollouts: NES's `epochs` epochs of 2N (antithetic
// pairs) and the final bound's N m.
long long PlanRollouts(long long n_envs, long long samples_per_env, int epochs);

}  // namespace pac
