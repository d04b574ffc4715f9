// The bound maths against values computed by hand (mpmath at 50 digits,
// bisection on kl(p || q) = c; the script is in the comments), the KL-inverse's
// edges, monotonicity over a grid, and the domain errors.
#include "core/pacbayes/bounds.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pac {
namespace {

TEST(BoundsTest, BernoulliKlMatchesTheFormula) {
  EXPECT_NEAR(BernoulliKl(0.1, 0.3), 0.11632175658600450078, 1e-15);
  EXPECT_EQ(BernoulliKl(0.4, 0.4), 0.0);
  EXPECT_NEAR(BernoulliKl(0.0, 0.5), std::log(2.0), 1e-15);  // 0 ln 0 = 0
  EXPECT_TRUE(std::isinf(BernoulliKl(0.5, 1.0)));
  EXPECT_TRUE(std::isinf(BernoulliKl(0.5, 0.0)));
  EXPECT_EQ(BernoulliKl(1.0, 1.0), 0.0);
}

TEST(BoundsTest, KlInverseMatchesHandComputedValues) {
  // mpmath: lo, hi = p, 1; 400 halvings keeping kl(p || lo) <= c.
  EXPECT_NEAR(KlInverse(0.1, 0.05), 0.22007860110692461786, 1e-10);
  EXPECT_NEAR(KlInverse(0.3, 0.001), 0.32075102827713907447, 1e-10);
  EXPECT_NEAR(KlInverse(0.9, 0.5), 0.9997383425909987797, 1e-10);
  EXPECT_NEAR(KlInverse(0.02, 10.0), 0.99996650521693236132, 1e-10);
  EXPECT_NEAR(KlInverse(0.5, 1e-8), 0.50007071067776510136, 1e-10);
  // p = 0 has a closed form: kl(0 || q) = -ln(1 - q), so q = 1 - e^-c.
  for (const double c : {1e-12, 1e-6, 0.2, 3.0, 30.0}) EXPECT_NEAR(KlInverse(0.0, c), -std::expm1(-c), 1e-12) << c;
  EXPECT_NEAR(KlInverse(0.0, 0.2), 0.18126924692201814133, 1e-10);
}

TEST(BoundsTest, KlInverseEdges) {
  EXPECT_EQ(KlInverse(1.0, 0.5), 1.0);
  EXPECT_EQ(KlInverse(0.37, 0.0), 0.37);
  EXPECT_EQ(KlInverse(0.0, 0.0), 0.0);
  // A large c: as close to 1 as doubles go, never past it.
  EXPECT_LE(KlInverse(0.5, 1e6), 1.0);
  EXPECT_GT(KlInverse(0.5, 1e6), 1.0 - 1e-12);
  EXPECT_EQ(KlInverse(0.0, 800.0), 1.0 - 0x1p-53);  // 1 - e^-800 rounds to the double below 1
  // The root is the root: kl(p || kl^-1(p || c)) = c.
  for (const double p : {1e-9, 0.01, 0.2, 0.5, 0.93}) {
    for (const double c : {1e-9, 1e-4, 0.05, 1.0}) {
      const double q = KlInverse(p, c);
      EXPECT_NEAR(BernoulliKl(p, q), c, 1e-9 * std::max(1.0, c)) << p << " " << c;
      EXPECT_GE(q, p);
    }
  }
}

TEST(BoundsTest, KlInverseIsMonotoneInBothArguments) {
  // A 100 x 100 grid: p from 0 to 1, c from 1e-6 to 10 (logarithmic).
  constexpr int n = 100;
  double q[n][n];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) q[i][j] = KlInverse(i / (n - 1.0), 1e-6 * std::pow(1e7, j / (n - 1.0)));
  }
  int violations = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i > 0 && q[i][j] < q[i - 1][j]) ++violations;
      if (j > 0 && q[i][j] < q[i][j - 1]) ++violations;
      if (!(q[i][j] >= 0.0 && q[i][j] <= 1.0)) ++violations;
    }
  }
  EXPECT_EQ(violations, 0);
}

TEST(BoundsTest, GaussianKlAndTheBoundsMatchHandComputedValues) {
  Eigen::VectorXd mu(3), log_var(3);
  mu << 0.5, -1.0, 0.0;
  log_var << 0.0, std::log(0.25), std::log(2.0);
  // 0.5 [(1 + 0.25 - 1 - 0) + (0.25 + 1 - 1 - ln 0.25) + (2 + 0 - 1 - ln 2)]
  EXPECT_NEAR(GaussianKlToStandard(mu, log_var), 0.5 * (0.25 + 0.25 + std::log(4.0) + 1.0 - std::log(2.0)), 1e-15);
  EXPECT_EQ(GaussianKlToStandard(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(5)), 0.0);
  // KL 5.3, C_hat 0.07, N 1000, L 10000, delta 0.009, delta' 0.001 (mpmath):
  const BoundReport r = ComputeBounds(5.3, 0.07, 1000, 10000, 0.009, 0.001);
  EXPECT_NEAR(r.R, 0.0070787777608484657524, 1e-12);
  EXPECT_NEAR(r.maurer, 0.15413547266669668952, 1e-12);
  EXPECT_NEAR(r.c_bar, 0.08038454798536318549, 1e-10);
  EXPECT_NEAR(r.c_bound, 0.13398606193442393179, 1e-10);
  EXPECT_NEAR(r.guaranteed_success(), 1.0 - 0.13398606193442393179, 1e-10);
  EXPECT_NEAR(PacR(5.3, 1000, 0.009), r.R, 1e-15);
  EXPECT_LT(r.c_bar, r.c_bound);  // the final bound is looser than its input
}

TEST(BoundsTest, OutOfDomainArgumentsAreNamed) {
  const auto message = [](auto&& call) {
    try {
      call();
    } catch (const BoundError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { ComputeBounds(1.0, 0.1, 0, 100, 0.009, 0.001); }).find("N = 0"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(1.0, 0.1, 100, 0, 0.009, 0.001); }).find("L (samples) = 0"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(1.0, 0.1, 100, 100, 1.0, 0.001); }).find("delta = 1"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(1.0, 0.1, 100, 100, 0.009, 0.0); }).find("delta' = 0"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(1.0, 1.5, 100, 100, 0.009, 0.001); }).find("empirical cost"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(-1.0, 0.1, 100, 100, 0.009, 0.001); }).find("KL"), std::string::npos);
  EXPECT_NE(message([] { ComputeBounds(1.0, 0.1, 100, 100, 0.6, 0.5); }).find("below 1"), std::string::npos);
  EXPECT_NE(message([] { KlInverse(0.5, -1.0); }).find("non-negative"), std::string::npos);
}

}  // namespace
}  // namespace pac
