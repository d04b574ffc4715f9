#pragma once
// The PAC-Bayes bounds of the paper (SPEC.md, "Bounds"), as pure functions.
// Each cites the formula it implements; costs lie in [0, 1], N is the number
// of training environments, delta and delta' the confidence parameters.
#include <Eigen/Core>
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
// monotone kl(p || .) over [p, 1] to the last bit (well inside 1e-10);
// p = 1 gives 1, c = 0 gives p. SPEC.md: "KL-inverse".
double KlInverse(double p, double c);

// KL(N(mu, diag sigma^2) || N(0, I)) = 0.5 sum(sigma^2 + mu^2 - 1 - ln sigma^2),
// with the posterior given as mu and log sigma^2 (SPEC.md, the first formula).
double GaussianKlToStandard(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var);

// R(P, P0) = (KL + ln(2 sqrt(N) / delta)) / (2N).
double PacR(double kl, long long n_envs, double delta);

// Maurer's bound, the training objective: C_PAC = C_S(P) + sqrt(R).
double MaurerBound(double empirical_cost, double kl, long long n_envs, double delta);

// The sample convergence bound: C_bar = kl^-1(C_hat || ln(2/delta') / L),
// C_hat the mean of L independent costs (the paper: L policies each in all N
// environments; SPEC.md's independent estimator: L = N m rollouts, a fresh z each).
double SampleConvergenceBound(double c_hat, long long samples, double delta_prime);

// The final bound: C_bound = kl^-1(C_bar || (KL + ln(2 sqrt(N)/delta)) / N).
double FinalBound(double c_bar, double kl, long long n_envs, double delta);

// Everything the calculator prints, from one set of arguments (validated).
struct BoundReport {
  double R = 0.0, maurer = 0.0, c_bar = 0.0, c_bound = 0.0;
  double guaranteed_success() const { return 1.0 - c_bound; }
};
BoundReport ComputeBounds(double kl, double empirical_cost, long long n_envs, long long samples, double delta, double delta_prime);

}  // namespace pac
