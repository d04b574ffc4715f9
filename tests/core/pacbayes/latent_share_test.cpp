// How much of success is the latent's: the counts and variances by hand on a
// small case, and the permutation p-value's behaviour on outcomes made with
// and without a latent that matters.
#include "core/pacbayes/latent_share.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "core/util/rng.h"

namespace pac {
namespace {

TEST(LatentShareTest, CountsAndVariancesByHand) {
  // Policy 0 succeeds in all three environments, policy 1 only in the last.
  const LatentShare s = MeasureLatentShare({{true, false}, {true, false}, {true, true}}, 4000, 7);
  EXPECT_EQ(s.policies, 2);
  EXPECT_EQ(s.environments, 3);
  EXPECT_EQ(s.successes, (std::vector<long long>{3, 1}));
  EXPECT_DOUBLE_EQ(s.variance, 2.0);         // ((3 - 2)^2 + (1 - 2)^2) / 1
  EXPECT_DOUBLE_EQ(s.chance_variance, 1.0);  // 1 * 1 / (2 * 1) twice, 0 for the third
  EXPECT_DOUBLE_EQ(s.ratio, 2.0);
  // Dealt at random, the first two environments' successes land on one policy half the time: counts (3, 1) or (1, 3).
  EXPECT_NEAR(s.p_value, 0.5, 0.03);
  const nlohmann::json j = s.ToJson();
  EXPECT_EQ(j.at("successes"), (nlohmann::json{3, 1}));
  EXPECT_EQ(j.at("permutations"), 4000);
}

TEST(LatentShareTest, EnvironmentsThatAlwaysOrNeverSucceedCarryNoEvidence) {
  const LatentShare s = MeasureLatentShare({{true, true, true}, {false, false, false}}, 100);
  EXPECT_EQ(s.successes, (std::vector<long long>{1, 1, 1}));
  EXPECT_EQ(s.chance_variance, 0.0);
  EXPECT_EQ(s.ratio, 0.0);
  EXPECT_EQ(s.p_value, 1.0);
}

std::vector<std::vector<bool>> Outcomes(std::uint64_t seed, int envs, int k, bool latent_matters) {
  Rng rng(seed);
  std::vector<double> policy_rate(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) policy_rate[static_cast<std::size_t>(i)] = 0.35 + 0.5 * i / (k - 1.0);
  std::vector<std::vector<bool>> out(static_cast<std::size_t>(envs), std::vector<bool>(static_cast<std::size_t>(k)));
  for (auto& row : out) {
    const double env_rate = rng.Uniform(0.05, 0.95);
    for (int i = 0; i < k; ++i) {
      row[static_cast<std::size_t>(i)] = rng.Uniform() < (latent_matters ? policy_rate[static_cast<std::size_t>(i)] : env_rate);
    }
  }
  return out;
}

TEST(LatentShareTest, ThePValueIsSmallWhereTheLatentMattersAndUniformWhereItDoesNot) {
  // Environments with their own rates, any policy meeting them by chance: the ratio is about 1 and the
  // p-value about uniform. Of 300 such cases, p < 0.05 in about 15 and p < 0.2 in about 60; the bounds
  // are the binomial's 0.001 and 0.999 quantiles, so a p-value stuck at 1, or one that is too small, fails.
  int below_005 = 0, below_02 = 0;
  double ratios = 0.0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const LatentShare s = MeasureLatentShare(Outcomes(seed, 100, 10, false), 200, seed);
    below_005 += s.p_value < 0.05 ? 1 : 0;
    below_02 += s.p_value < 0.2 ? 1 : 0;
    ratios += s.ratio;
  }
  EXPECT_GE(below_005, 5);
  EXPECT_LE(below_005, 27);
  EXPECT_GE(below_02, 40);
  EXPECT_LE(below_02, 81);
  EXPECT_NEAR(ratios / 300.0, 1.0, 0.08);  // about 3 standard errors of the mean ratio
  // Policies of rates 0.35 to 0.85 whatever the environment: far above chance, the smallest p-value there is.
  const LatentShare s = MeasureLatentShare(Outcomes(99, 200, 10, true), 300);
  EXPECT_GT(s.ratio, 5.0);
  EXPECT_DOUBLE_EQ(s.p_value, 1.0 / 301.0);
  EXPECT_LT(s.successes.front(), s.successes.back());
}

TEST(LatentShareTest, MalformedOutcomesAreRefused) {
  EXPECT_THROW(MeasureLatentShare({}), std::invalid_argument);
  EXPECT_THROW(MeasureLatentShare({{true}, {false}}), std::invalid_argument);
  EXPECT_THROW(MeasureLatentShare({{true, false}, {true}}), std::invalid_argument);
  EXPECT_THROW(MeasureLatentShare({{true, false}}, -1), std::invalid_argument);
}

}  // namespace
}  // namespace pac
