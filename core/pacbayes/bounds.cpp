#include "core/pacbayes/bounds.h"

#include <algorithm>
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
  // practice some 60). The root lies in [lo, hi]: hi is the end that does
  // not understate an upper bound.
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
  return hi;
}

double GaussianKlToStandard(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) {
  if (mu.size() != log_var.size()) {
    throw BoundError("mu has " + std::to_string(mu.size()) + " dimensions, log sigma^2 " + std::to_string(log_var.size()));
  }
  double sum = 0.0;
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    const double lv = log_var[i];
    if (!std::isfinite(lv) || !std::isfinite(mu[i])) throw BoundError("mu or log sigma^2 of dimension " + std::to_string(i) + " is not finite");
    // sigma^2 - 1 - ln sigma^2 = e^lv - 1 - lv >= 0: near 0 its series (the
    // subtraction would lose every digit there and can come out below 0).
    const double t = std::abs(lv) < 1e-4 ? lv * lv * (0.5 + lv * (1.0 / 6.0 + lv / 24.0)) : std::expm1(lv) - lv;
    sum += mu[i] * mu[i] + std::max(0.0, t);
  }
  return 0.5 * sum;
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
  CheckUnit(empirical_cost, "the empirical cost");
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

Guarantees ComputeGuarantees(double kl, double emp_failure, double emp_cost, bool costs_binary, long long n_envs, long long samples,
                             double delta, double delta_prime) {
  CheckDelta(delta, "delta");
  CheckDelta(delta_prime, "delta'");
  CheckUnit(emp_failure, "the empirical failure rate");
  CheckUnit(emp_cost, "the empirical cost");
  if (costs_binary && emp_failure != emp_cost) {
    throw BoundError("a task whose cost is 0 or 1 has failure rate " + Num(emp_failure) + " but mean cost " + Num(emp_cost) +
                     ": they must be equal");
  }
  Guarantees g;
  g.costs_binary = costs_binary;
  g.delta = delta;
  g.delta_prime = delta_prime;
  g.kl = kl;
  g.n_envs = n_envs;
  g.samples = samples;
  g.emp_failure = emp_failure;
  g.emp_cost = emp_cost;
  // One statement takes all of delta and delta'; two take half each (the union bound).
  const double share = costs_binary ? 1.0 : 0.5;
  g.delta_each = share * delta;
  g.delta_prime_each = share * delta_prime;
  g.failure = ComputeBounds(kl, emp_failure, n_envs, samples, g.delta_each, g.delta_prime_each);
  g.cost = costs_binary ? g.failure : ComputeBounds(kl, emp_cost, n_envs, samples, g.delta_each, g.delta_prime_each);
  return g;
}

nlohmann::json Guarantees::ToJson() const {
  const auto bound = [](const BoundReport& r) { return nlohmann::json{{"R", r.R}, {"maurer", r.maurer}, {"c_bar", r.c_bar}, {"c_bound", r.c_bound}}; };
  return {{"costs_binary", costs_binary},
          {"kl", kl},
          {"n_envs", n_envs},
          {"bound_samples", samples},
          {"delta", delta},
          {"delta_prime", delta_prime},
          {"split",
           {{"statements", costs_binary ? 1 : 2},
            {"delta_each", delta_each},
            {"delta_prime_each", delta_prime_each},
            {"rule", costs_binary ? "the cost is the failure indicator: one statement, made with all of delta and delta'"
                                  : "two statements (failure, cost), each made with half of delta and half of delta'; by the union bound both hold with probability at least 1 - delta - delta'"}}},
          {"emp_failure", emp_failure},
          {"emp_cost", emp_cost},
          {"failure", bound(failure)},
          {"cost", bound(cost)},
          {"guaranteed_success", guaranteed_success()},
          {"cost_bound", cost_bound()},
          {"probability_each", probability_each()},
          {"probability_both", probability_both()}};
}

}  // namespace pac
