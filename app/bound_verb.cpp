// bound: the PAC-Bayes calculator (core/pacbayes/bounds.h) from the numbers
// behind a guarantee: the posterior's KL to the prior, the empirical cost
// and how many independent samples it is the mean of, N, delta and delta'.
// With --emp-failure as well, the two statements a certificate makes (the
// failure rate's bound, the cost's bound) with delta and delta' split.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/pacbayes/bounds.h"
#include "core/util/error.h"

namespace pac {

int RunBoundVerb(const BoundVerbOptions& o) {
  if (o.emp_failure) {
    Guarantees g;
    try {
      g = ComputeGuarantees(o.kl, *o.emp_failure, o.emp_cost, false, o.n_envs, o.samples, o.delta, o.delta_prime);
    } catch (const BoundError& e) {
      throw UsageError(std::string("bound: ") + e.what());
    }
    if (o.json) {
      std::printf("%s\n", g.ToJson().dump(2).c_str());
      return 0;
    }
    std::printf("failure rate %.6f: c_bar %.6f  c_bound %.6f  guaranteed success %.4f (with probability %.4f)\n", g.emp_failure, g.failure.c_bar,
                g.failure.c_bound, g.guaranteed_success(), g.probability_each());
    std::printf("mean cost %.6f: c_bar %.6f  c_bound %.6f  cost bound %.4f (with probability %.4f)\n", g.emp_cost, g.cost.c_bar, g.cost.c_bound,
                g.cost_bound(), g.probability_each());
    std::printf("both hold with probability %.4f: each is made with delta %g and delta' %g, half of each (the union bound)\n",
                g.probability_both(), g.delta_each, g.delta_prime_each);
    return 0;
  }
  BoundReport r;
  try {
    r = ComputeBounds(o.kl, o.emp_cost, o.n_envs, o.samples, o.delta, o.delta_prime);
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  const nlohmann::json j{{"kl", o.kl},          {"emp_cost", o.emp_cost},  {"n_envs", o.n_envs}, {"samples", o.samples},
                         {"delta", o.delta},     {"delta_prime", o.delta_prime}, {"R", r.R},        {"maurer", r.maurer},
                         {"c_bar", r.c_bar},     {"c_bound", r.c_bound},    {"probability", 1.0 - o.delta - o.delta_prime}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("R %.6f   maurer %.6f   c_bar %.6f   c_bound %.6f\n", r.R, r.maurer, r.c_bar, r.c_bound);
    std::printf("expected cost at most %.4f with probability %.4f (N %lld, %lld samples, delta %g, delta' %g)\n", r.c_bound,
                1.0 - o.delta - o.delta_prime, o.n_envs, o.samples, o.delta, o.delta_prime);
    std::printf("a guaranteed success rate of %.4f only if the cost is the failure indicator (0 or 1); else give --emp-failure too\n",
                1.0 - r.c_bound);
  }
  return 0;
}

}  // namespace pac
