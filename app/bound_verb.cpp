// bound: the PAC-Bayes calculator (core/pacbayes/bounds.h) from the numbers
// behind a guarantee: the posterior's KL to the prior, the empirical cost
// and how many independent samples it is the mean of, N, delta and delta'.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/pacbayes/bounds.h"
#include "core/util/error.h"

namespace pac {

int RunBoundVerb(const BoundVerbOptions& o) {
  BoundReport r;
  try {
    r = ComputeBounds(o.kl, o.emp_cost, o.n_envs, o.samples, o.delta, o.delta_prime);
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  const nlohmann::json j{{"kl", o.kl},          {"emp_cost", o.emp_cost},       {"n_envs", o.n_envs},
                         {"samples", o.samples}, {"delta", o.delta},             {"delta_prime", o.delta_prime},
                         {"R", r.R},             {"maurer", r.maurer},           {"c_bar", r.c_bar},
                         {"c_bound", r.c_bound}, {"guaranteed_success", r.guaranteed_success()}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("R %.6f   maurer %.6f   c_bar %.6f   c_bound %.6f\n", r.R, r.maurer, r.c_bar, r.c_bound);
    std::printf("guaranteed success %.4f with probability %.4f (N %lld, %lld samples, delta %g, delta' %g)\n",
                r.guaranteed_success(), 1.0 - o.delta - o.delta_prime, o.n_envs, o.samples, o.delta, o.delta_prime);
  }
  return 0;
}

}  // namespace pac
