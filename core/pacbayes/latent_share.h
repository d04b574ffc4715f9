#pragma once
// How much of a prior's success is its latent's and how much the
// environment's. K policies, each one latent z_k used in every environment,
// are rolled out in E environments. If which policy succeeds in an
// environment did not depend on the policy (each environment has its own
// rate and any policy meets it by chance), a distribution over z has little
// to find and fine-tuning it gains little however long NES runs. If some
// latents succeed in more environments than others, beyond chance, it has
// something to move towards.
//
// The statistic is the spread of the K policies' success counts over the
// environments against the spread chance alone would give them: with
// environment e's K outcomes exchangeable across the policies, the count of
// policy k has variance sum_e p_e (1 - p_e), estimated without bias by
// sum_e s_e (K - s_e) / (K (K - 1)) from the s_e successes in e. Their ratio
// is about 1 with nothing to find and above 1 otherwise. Its p-value comes
// from permutations (each environment's outcomes shuffled among its
// policies, seeded): exact under that null, with no normal approximation.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace pac {

struct LatentShare {
  int policies = 0;                 // K
  long long environments = 0;       // E
  std::vector<long long> successes;  // each policy's successes over the E environments
  double variance = 0.0;            // their sample variance across the K policies (divisor K - 1)
  double chance_variance = 0.0;     // what it would be if the environment alone decided (estimated)
  double ratio = 0.0;               // variance / chance_variance (0 when chance_variance is 0)
  int permutations = 0;
  double p_value = 1.0;  // the share of permutations whose variance is at least the observed, (1 + count) / (1 + permutations)
  nlohmann::json ToJson() const;
};

// `outcomes[e][k]`: whether policy k succeeded in environment e. Throws
// std::invalid_argument (naming the sizes) for fewer than 2 policies or rows
// of unequal length. `permutations` 0 skips the p-value (1).
LatentShare MeasureLatentShare(const std::vector<std::vector<bool>>& outcomes, int permutations = 2000,
                               std::uint64_t seed = 0x6c6174656e74ull);

}  // namespace pac
