// The paired comparison of eval: McNemar's exact p-value against mpmath at 50
// digits (2 * sum_{i <= min(b, c)} binomial(b + c, i) / 2^(b + c), capped at
// 1), the four counts, the difference and its standard error by hand.
#include "core/pacbayes/paired.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace pac {
namespace {

TEST(PairedTest, McNemarExactPMatchesTheBinomialTail) {
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);  // no discordant pair: no evidence either way
  EXPECT_EQ(McNemarExactP(3, 3), 1.0);
  EXPECT_EQ(McNemarExactP(1, 0), 1.0);
  EXPECT_NEAR(McNemarExactP(1, 6), 0.125, 1e-12);
  EXPECT_NEAR(McNemarExactP(0, 12), 0.00048828125, 1e-14);
  EXPECT_NEAR(McNemarExactP(14, 20) / 0.39152830513194203377, 1.0, 1e-9);
  EXPECT_NEAR(McNemarExactP(8, 34) / 0.000068771114911214681342, 1.0, 1e-9);
  EXPECT_NEAR(McNemarExactP(40, 70) / 0.0054474295114444823029, 1.0, 1e-9);
  EXPECT_NEAR(McNemarExactP(150, 190) / 0.034270046533293805889, 1.0, 1e-9);
  // Symmetric in its arguments: the test is two-sided.
  EXPECT_EQ(McNemarExactP(34, 8), McNemarExactP(8, 34));
  EXPECT_THROW(McNemarExactP(-1, 3), std::invalid_argument);
}

TEST(PairedTest, CountsTheFourKindsOfPairAndTheDifference) {
  // 500 environments: 420 both succeed, 14 only the prior, 20 only the posterior, 46 neither.
  std::vector<bool> prior, post;
  const auto add = [&](int count, bool a, bool p) {
    for (int i = 0; i < count; ++i) {
      prior.push_back(a);
      post.push_back(p);
    }
  };
  add(420, true, true);
  add(14, true, false);
  add(20, false, true);
  add(46, false, false);
  const PairedComparison r = ComparePaired(prior, post);
  EXPECT_EQ(r.n, 500);
  EXPECT_EQ(r.both, 420);
  EXPECT_EQ(r.prior_only, 14);
  EXPECT_EQ(r.posterior_only, 20);
  EXPECT_EQ(r.neither, 46);
  EXPECT_NEAR(r.difference(), 0.012, 1e-15);  // 0.880 - 0.868 = (20 - 14) / 500
  EXPECT_NEAR(r.difference_se(), 0.011649549347506966, 1e-15);
  EXPECT_NEAR(r.mcnemar_p() / 0.39152830513194203377, 1.0, 1e-9);
  EXPECT_EQ(PairedSentence(r),
            "Paired on the same 500 test environments: the posterior succeeds where the prior fails in 20, the reverse in 14; "
            "difference +0.012 (standard error 0.012), McNemar's exact two-sided p = 0.39.");
  // results.json's form and back.
  const nlohmann::json j = PairedToJson(r);
  EXPECT_EQ(j.at("posterior_only"), 20);
  EXPECT_NEAR(j.at("mcnemar_p").get<double>(), r.mcnemar_p(), 0.0);
  const PairedComparison back = PairedFromJson(j);
  EXPECT_EQ(back.n, 500);
  EXPECT_EQ(back.both, 420);
  EXPECT_EQ(back.prior_only, 14);
  EXPECT_EQ(back.posterior_only, 20);
  EXPECT_EQ(back.neither, 46);
  EXPECT_THROW(ComparePaired({true, false}, {true}), std::invalid_argument);
}

}  // namespace
}  // namespace pac
