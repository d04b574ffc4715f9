#pragma once
// The PAC-Bayes bounds of the paper (their formulas: docs/PACBAYES.md), as pure functions.
// Each cites the formula it implements; costs lie in [0, 1], N is the number
// of training environments, delta and delta' the confidence parameters.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pac {

// A bound asked for with arguments outside their domain (N or L of zero, a
// delta outside (0, 1), a cost outside [0, 1]): the message names the argument.
struct BoundError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// kl(p || q) = p ln(p/q) + (1 - p) ln((1 - p)/(1 - q)), the Bernoulli
// relative entropy, with 0 ln 0 = 0 (infinite where q is 0 or 1 and p is not).
double BernoulliKl(double p, double q);

// kl^-1(p || c) = sup { q in [p, 1] : kl(p || q) <= c }, by bisection on the
// monotone kl(p || .) over [p, 1] until the bracket is two neighbouring
// doubles; the bracket's upper end is returned, the conservative one for an
// upper bound (kl(p || result) > c unless the result is 1). p = 1 gives 1,
// c = 0 gives p. 
double KlInverse(double p, double c);

// KL(N(mu, diag sigma^2) || N(0, I)) = 0.5 sum(sigma^2 + mu^2 - 1 - ln sigma^2),
// with the posterior given as mu and log sigma^2 (docs/PACBAYES.md).
// Each dimension's sigma^2 - 1 - ln sigma^2 is computed as expm1 minus the
// logarithm (a series near 0) and is never below 0, so the KL of a posterior
// next to the prior is small and non-negative, never a rounding error below 0.
double GaussianKlToStandard(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var);

// R(P, P0) = (KL + ln(2 sqrt(N) / delta)) / (2N).
double PacR(double kl, long long n_envs, double delta);

// Maurer's bound, the training objective: C_PAC = C_S(P) + sqrt(R).
double MaurerBound(double empirical_cost, double kl, long long n_envs, double delta);

// The sample convergence bound: C_bar = kl^-1(C_hat || ln(2/delta') / L),
// C_hat the mean of L independent costs (the paper: L policies each in all N
// environments; the independent estimator: L = N m rollouts, a fresh z each).
double SampleConvergenceBound(double c_hat, long long samples, double delta_prime);

// The final bound: C_bound = kl^-1(C_bar || (KL + ln(2 sqrt(N)/delta)) / N).
double FinalBound(double c_bar, double kl, long long n_envs, double delta);

// The bounds of one loss from one set of arguments (validated): with
// probability at least 1 - delta - delta', the posterior's expected loss on
// new environments is at most c_bound.
struct BoundReport {
  double R = 0.0, maurer = 0.0, c_bar = 0.0, c_bound = 0.0;
};
BoundReport ComputeBounds(double kl, double empirical_cost, long long n_envs, long long samples, double delta, double delta_prime);

// What a posterior's rollouts certify: two losses bounded from the same
// rollouts. The failure indicator 1 - success gives the guaranteed success
// 1 - C_bound(failure); the task's cost gives the cost bound C_bound(cost).
// Where a task's cost is its failure indicator (grasp, nav: 0 or 1) the two
// are one statement, made with the whole of delta and delta'. Otherwise
// (push: the box's distance short of the target) there are two statements,
// and both hold together only by the union bound: each is made with half of
// delta and half of delta', so each holds with probability at least
// 1 - (delta + delta') / 2 and both at once with at least 1 - delta - delta'.
struct Guarantees {
  bool costs_binary = false;  // one statement (cost == failure indicator)
  double delta = 0.0, delta_prime = 0.0;            // the totals asked for
  double delta_each = 0.0, delta_prime_each = 0.0;  // what each statement is made with
  double kl = 0.0;
  long long n_envs = 0, samples = 0;                // N, and the samples C_hat is the mean of
  double emp_failure = 0.0, emp_cost = 0.0;         // the rollouts' failure rate and mean cost
  BoundReport failure, cost;
  double guaranteed_success() const { return 1.0 - failure.c_bound; }
  double cost_bound() const { return cost.c_bound; }
  double probability_each() const { return 1.0 - delta_each - delta_prime_each; }
  double probability_both() const { return 1.0 - delta - delta_prime; }
  // {"costs_binary", "delta", ..., "failure": {...}, "cost": {...},
  // "guaranteed_success", "cost_bound", "probability_each", "probability_both",
  // "split"}: the one writer of a guarantee's JSON.
  nlohmann::json ToJson() const;
};
// Throws BoundError for arguments out of their domain, and for a task with
// 0/1 costs whose failure rate and mean cost differ (one of them is wrong).
Guarantees ComputeGuarantees(double kl, double emp_failure, double emp_cost, bool costs_binary, long long n_envs, long long samples,
                             double delta, double delta_prime);

}  // namespace pac
