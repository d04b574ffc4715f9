#include "core/pacbayes/latent_share.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/util/rng.h"

namespace pac {
namespace {

double SampleVariance(const std::vector<long long>& x) {
  const double n = static_cast<double>(x.size());
  const double mean = static_cast<double>(std::accumulate(x.begin(), x.end(), 0LL)) / n;
  double ss = 0.0;
  for (const long long v : x) ss += (static_cast<double>(v) - mean) * (static_cast<double>(v) - mean);
  return ss / (n - 1.0);
}

}  // namespace

nlohmann::json LatentShare::ToJson() const {
  return {{"policies", policies},     {"environments", environments}, {"successes", successes},
          {"variance", variance},     {"chance_variance", chance_variance}, {"ratio", ratio},
          {"permutations", permutations}, {"p_value", p_value}};
}

LatentShare MeasureLatentShare(const std::vector<std::vector<bool>>& outcomes, int permutations, std::uint64_t seed) {
  LatentShare s;
  s.environments = static_cast<long long>(outcomes.size());
  if (outcomes.empty()) throw std::invalid_argument("latent share: no environments");
  const std::size_t k = outcomes.front().size();
  if (k < 2) throw std::invalid_argument("latent share: " + std::to_string(k) + " policies (it takes at least 2)");
  for (std::size_t e = 0; e < outcomes.size(); ++e) {
    if (outcomes[e].size() != k) {
      throw std::invalid_argument("latent share: environment " + std::to_string(e) + " has " + std::to_string(outcomes[e].size()) +
                                  " outcomes, not " + std::to_string(k));
    }
  }
  if (permutations < 0) throw std::invalid_argument("latent share: " + std::to_string(permutations) + " permutations");
  s.policies = static_cast<int>(k);
  s.successes.assign(k, 0);
  const double kk = static_cast<double>(k);
  std::vector<int> per_env(outcomes.size(), 0);
  for (std::size_t e = 0; e < outcomes.size(); ++e) {
    for (std::size_t i = 0; i < k; ++i) {
      if (outcomes[e][i]) {
        ++s.successes[i];
        ++per_env[e];
      }
    }
    s.chance_variance += static_cast<double>(per_env[e]) * (kk - per_env[e]) / (kk * (kk - 1.0));
  }
  s.variance = SampleVariance(s.successes);
  s.ratio = s.chance_variance > 0.0 ? s.variance / s.chance_variance : 0.0;
  s.permutations = permutations;
  if (permutations == 0) return s;
  // Under the null, an environment's s_e successes fall on s_e of its K
  // policies uniformly at random: each permutation deals them out afresh.
  Rng rng(seed);
  std::vector<int> slots(k);
  std::vector<long long> counts(k);
  long long at_least = 0;
  for (int r = 0; r < permutations; ++r) {
    std::fill(counts.begin(), counts.end(), 0LL);
    for (const int m : per_env) {
      // An environment all K succeed in adds one to every count, one none
      // succeed in adds nothing: neither moves the variance.
      if (m == 0 || m == static_cast<int>(k)) continue;
      std::iota(slots.begin(), slots.end(), 0);
      for (int j = 0; j < m; ++j) {  // the first m of a partial Fisher-Yates shuffle
        const int pick = rng.UniformInt(j, static_cast<int>(k) - 1);
        std::swap(slots[static_cast<std::size_t>(j)], slots[static_cast<std::size_t>(pick)]);
        ++counts[static_cast<std::size_t>(slots[static_cast<std::size_t>(j)])];
      }
    }
    // A tolerance for the variance's rounding: a permutation that deals the same counts counts as at least the observed.
    if (SampleVariance(counts) >= s.variance - 1e-9 * std::max(1.0, s.variance)) ++at_least;
  }
  s.p_value = (1.0 + static_cast<double>(at_least)) / (1.0 + static_cast<double>(permutations));
  return s;
}

}  // namespace pac
