#include "core/pacbayes/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pac {

std::string PlanTarget::Describe() const {
  char b[64];
  std::snprintf(b, sizeof b, "%s %g", kind == Kind::kSuccess ? "guaranteed success >=" : "expected cost <=", value);
  return b;
}

Guarantees GuaranteesAt(const PlanInputs& in, long long n_envs) {
  if (in.samples_per_env < 1) throw BoundError("samples per environment m = " + std::to_string(in.samples_per_env) + " must be at least 1");
  if (n_envs > 0 && in.samples_per_env > (1LL << 62) / n_envs) throw BoundError("N m overflows");
  return ComputeGuarantees(in.kl, in.emp_failure, in.emp_cost, in.costs_binary, n_envs, n_envs * in.samples_per_env, in.delta, in.delta_prime);
}

bool Reaches(const Guarantees& g, const PlanTarget& target) {
  return target.kind == PlanTarget::Kind::kSuccess ? g.guaranteed_success() >= target.value : g.cost_bound() <= target.value;
}

PlanAnswer PlanEnvironments(const PlanInputs& in, const PlanTarget& target, long long max_n) {
  if (!(target.value > 0.0 && target.value < 1.0)) {
    throw BoundError("the target " + std::to_string(target.value) + " must lie in (0, 1)");
  }
  if (max_n < 1) throw BoundError("max N " + std::to_string(max_n) + " must be at least 1");
  PlanAnswer a;
  a.max_n = max_n;
  a.limit = target.kind == PlanTarget::Kind::kSuccess ? 1.0 - in.emp_failure : in.emp_cost;
  a.at = GuaranteesAt(in, 1);  // validates the inputs once
  a.beyond_limit = target.kind == PlanTarget::Kind::kSuccess ? target.value >= a.limit : target.value <= a.limit;
  const Guarantees top = GuaranteesAt(in, max_n);
  if (a.beyond_limit || !Reaches(top, target)) {
    a.reachable = false;
    a.n_envs = max_n;
    a.at = top;
    return a;
  }
  // Reaches(N) is false below the answer and true from it on: bisect.
  long long lo = 0, hi = max_n;  // Reaches(lo) false (N = 0 reaches nothing), Reaches(hi) true
  Guarantees at_hi = top;
  while (hi - lo > 1) {
    const long long mid = lo + (hi - lo) / 2;
    const Guarantees g = GuaranteesAt(in, mid);
    if (Reaches(g, target)) {
      hi = mid;
      at_hi = g;
    } else {
      lo = mid;
    }
  }
  a.reachable = true;
  a.n_envs = hi;
  a.at = at_hi;
  return a;
}

nlohmann::json PlanAnswer::ToJson() const {
  return {{"reachable", reachable}, {"n_envs", n_envs},     {"guarantees", at.ToJson()}, {"limit", limit},
          {"beyond_limit", beyond_limit}, {"max_n", max_n}};
}

std::vector<PlanPoint> PlanCurve(const PlanInputs& in, long long from, long long to, int points) {
  std::vector<PlanPoint> out;
  from = std::max(1LL, from);
  to = std::max(from, to);
  points = std::max(2, points);
  long long last = 0;
  for (int i = 0; i < points; ++i) {
    const double t = static_cast<double>(i) / (points - 1);
    const long long n = std::llround(std::exp(std::log(static_cast<double>(from)) * (1.0 - t) + std::log(static_cast<double>(to)) * t));
    if (n <= last) continue;
    last = n;
    const Guarantees g = GuaranteesAt(in, n);
    out.push_back({n, g.guaranteed_success(), g.cost_bound()});
  }
  return out;
}

long long PlanRollouts(long long n_envs, long long samples_per_env, int epochs) {
  return static_cast<long long>(epochs) * 2 * n_envs + n_envs * samples_per_env;
}

}  // namespace pac
