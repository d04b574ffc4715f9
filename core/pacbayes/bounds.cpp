#include "core/pacbayes/bounds.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace pac {
namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void CheckUnit(double v, const char* name) {
  if (!(v >= 0.0 && v <= 1.0)) throw BoundError(std::string(name) + " = " + Num(v) + " is not in [0, 1]");
}
void CheckDelta(double d, const char* name) {
  if (!(d > 0.0 && d < 1.0)) throw BoundError(std::string(name) + " = " + Num(d) + " is not in (0, 1)");
}
void CheckCount(long long n, const char* name) {
  if (n <= 0) throw BoundError(std::string(name) + " = " + std::to_string(n) + " must be at least 1");
}
void CheckKl(double kl, const char* name) {
  if (!(kl >= 0.0) || std::isinf(kl)) throw BoundError(std::string(name) + " = " + Num(kl) + " must be finite and non-negative");
}

// x ln(x / y), with 0 ln 0 = 0.
double XLogXOverY(double x, double y) {
  if (x == 0.0) return 0.0;
  if (y == 0.0) return std::numeric_limits<double>::infinity();
  return x * std::log(x / y);
}

}  // namespace

double BernoulliKl(double p, double q) {
  CheckUnit(p, "p");
  CheckUnit(q, "q");
  return XLogXOverY(p, q) + XLogXOverY(1.0 - p, 1.0 - q);
}

double KlInverse(double p, double c) {
  CheckUnit(p, "p");
  if (!(c >= 0.0)) throw BoundError("c = " + Num(c) + " must be non-negative");
  if (p >= 1.0) return 1.0;
  if (c == 0.0) return p;
  // kl(p || q) rises from 0 at q = p to infinity at q = 1: the largest q with
  // kl(p || q) <= c is the root. Bisection keeps lo feasible and hi not, and
  // halves until they are neighbouring doubles (at most about 1075 steps; in
  // practice some 60): exact to the representable precision.
  double lo = p, hi = 1.0;
  while (true) {
    const double mid = lo + 0.5 * (hi - lo);
    if (mid <= lo || mid >= hi) break;
    if (BernoulliKl(p, mid) <= c) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

double GaussianKlToStandard(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) {
  if (mu.size() != log_var.size()) {
    throw BoundError("mu has " + std::to_string(mu.size()) + " dimensions, log sigma^2 " + std::to_string(log_var.size()));
  }
  return 0.5 * (log_var.array().exp() + mu.array().square() - 1.0 - log_var.array()).sum();
}

double PacR(double kl, long long n_envs, double delta) {
  CheckKl(kl, "KL");
  CheckCount(n_envs, "N");
  CheckDelta(delta, "delta");
  const double n = static_cast<double>(n_envs);
  return (kl + std::log(2.0 * std::sqrt(n) / delta)) / (2.0 * n);
}

double MaurerBound(double empirical_cost, double kl, long long n_envs, double delta) {
  CheckUnit(empirical_cost, "the empirical cost");
  return empirical_cost + std::sqrt(PacR(kl, n_envs, delta));
}

double SampleConvergenceBound(double c_hat, long long samples, double delta_prime) {
  CheckUnit(c_hat, "the empirical cost");
  CheckCount(samples, "L (samples)");
  CheckDelta(delta_prime, "delta'");
  return KlInverse(c_hat, std::log(2.0 / delta_prime) / static_cast<double>(samples));
}

double FinalBound(double c_bar, double kl, long long n_envs, double delta) {
  CheckUnit(c_bar, "C_bar");
  CheckKl(kl, "KL");
  CheckCount(n_envs, "N");
  CheckDelta(delta, "delta");
  const double n = static_cast<double>(n_envs);
  return KlInverse(c_bar, (kl + std::log(2.0 * std::sqrt(n) / delta)) / n);
}

BoundReport ComputeBounds(double kl, double empirical_cost, long long n_envs, long long samples, double delta, double delta_prime) {
  CheckDelta(delta, "delta");
  CheckDelta(delta_prime, "delta'");
  if (!(delta + delta_prime < 1.0)) throw BoundError("delta + delta' must be below 1 (the bound holds with probability 1 - delta - delta')");
  BoundReport r;
  r.R = PacR(kl, n_envs, delta);
  r.maurer = MaurerBound(empirical_cost, kl, n_envs, delta);
  r.c_bar = SampleConvergenceBound(empirical_cost, samples, delta_prime);
  r.c_bound = FinalBound(r.c_bar, kl, n_envs, delta);
  return r;
}

}  // namespace pac
