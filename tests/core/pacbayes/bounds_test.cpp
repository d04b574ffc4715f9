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
  // 1 - e^-800 lies between the double below 1 and 1: the conservative end, 1.
  EXPECT_EQ(KlInverse(0.0, 800.0), 1.0);
  // The root is the root: kl(p || kl^-1(p || c)) = c.
  for (const double p : {1e-9, 0.01, 0.2, 0.5, 0.93}) {
    for (const double c : {1e-9, 1e-4, 0.05, 1.0}) {
      const double q = KlInverse(p, c);
      EXPECT_NEAR(BernoulliKl(p, q), c, 1e-9 * std::max(1.0, c)) << p << " " << c;
      EXPECT_GE(q, p);
    }
  }
}

TEST(BoundsTest, KlInverseReturnsTheConservativeEndOfItsBracket) {
  // The root lies between two neighbouring doubles; an upper bound must be
  // the upper one: kl(p || q) > c at the answer (unless it is 1), and the
  // double just below it is feasible. The lower end would understate C_bound.
  int below = 0;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const double p = i / 40.0 * 0.99, c = 1e-6 * std::pow(1e6, j / 40.0);
      const double q = KlInverse(p, c);
      if (q == 1.0) continue;
      if (!(BernoulliKl(p, q) > c)) ++below;
      EXPECT_LE(BernoulliKl(p, std::nextafter(q, 0.0)), c) << p << " " << c;
    }
  }
  EXPECT_EQ(below, 0);
}

TEST(BoundsTest, GaussianKlIsNeverNegativeNextToThePrior) {
  // e^lv - 1 - lv by subtraction is -5e-18 at lv = 1e-17 (and -2.8e-17 at 5e-16):
  // a posterior a rounding error from the prior must not get a KL below 0.
  for (const double lv : {1e-17, 3e-17, 1e-16, 5e-16, -1e-16, 1e-12, -1e-9, 1e-6, -3e-5, 1e-4}) {
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(10, lv);
    const double kl = GaussianKlToStandard(Eigen::VectorXd::Zero(10), v);
    EXPECT_GE(kl, 0.0) << lv;
    // 0.5 sum(lv^2 / 2 + lv^3 / 6 + lv^4 / 24 + ...) to within rounding.
    const double series = 10 * 0.5 * (lv * lv / 2.0 + lv * lv * lv / 6.0 + lv * lv * lv * lv / 24.0);
    EXPECT_NEAR(kl, series, 1e-11 * series) << lv;
  }
  // Away from 0 the formula itself.
  Eigen::VectorXd lv(2);
  lv << 0.3, -2.0;
  EXPECT_NEAR(GaussianKlToStandard(Eigen::VectorXd::Zero(2), lv), 0.5 * ((std::exp(0.3) - 1 - 0.3) + (std::exp(-2.0) - 1 + 2.0)), 1e-15);
}

TEST(BoundsTest, SuccessIsBoundedFromFailuresNotFromCosts) {
  // Every box 1 cm short of the target: cost 0.05 each, success 0. The cost's
  // bound alone would read as a guaranteed success of about 0.887; the failure
  // indicator's bound guarantees nothing.
  const Guarantees g = ComputeGuarantees(0.2, 1.0, 0.05, false, 500, 10000, 0.009, 0.001);
  EXPECT_EQ(g.guaranteed_success(), 0.0);
  EXPECT_GT(1.0 - g.cost_bound(), 0.88);
  EXPECT_LT(g.cost_bound(), 0.12);
  // Two statements: each with half of each delta, both together with 1 - delta - delta'.
  EXPECT_FALSE(g.costs_binary);
  EXPECT_DOUBLE_EQ(g.delta_each, 0.0045);
  EXPECT_DOUBLE_EQ(g.delta_prime_each, 0.0005);
  EXPECT_DOUBLE_EQ(g.probability_each(), 1.0 - 0.0045 - 0.0005);
  EXPECT_DOUBLE_EQ(g.probability_both(), 0.99);
  EXPECT_NEAR((1.0 - g.probability_each()) + (1.0 - g.probability_each()), 1.0 - g.probability_both(), 1e-15) << "the union bound";
  const BoundReport half = ComputeBounds(0.2, 0.05, 500, 10000, 0.0045, 0.0005);
  EXPECT_EQ(g.cost.c_bound, half.c_bound);
  EXPECT_EQ(g.cost.c_bar, half.c_bar);
  // Halving the deltas loosens each bound a little: a cost bound made with all of them is lower.
  EXPECT_LT(ComputeBounds(0.2, 0.05, 500, 10000, 0.009, 0.001).c_bound, g.cost.c_bound);
  // Near misses among successes: failure rate 0.1, mean cost 0.06. The success guarantee comes from the 0.1.
  const Guarantees m = ComputeGuarantees(1.0, 0.1, 0.06, false, 500, 10000, 0.009, 0.001);
  EXPECT_EQ(m.failure.c_bound, ComputeBounds(1.0, 0.1, 500, 10000, 0.0045, 0.0005).c_bound);
  EXPECT_LT(m.guaranteed_success(), 1.0 - m.cost_bound());
  // A 0/1 cost: one statement with all of both deltas, the two bounds the same.
  const Guarantees b = ComputeGuarantees(1.0, 0.1, 0.1, true, 500, 10000, 0.009, 0.001);
  EXPECT_TRUE(b.costs_binary);
  EXPECT_EQ(b.failure.c_bound, ComputeBounds(1.0, 0.1, 500, 10000, 0.009, 0.001).c_bound);
  EXPECT_EQ(b.failure.c_bound, b.cost.c_bound);
  EXPECT_DOUBLE_EQ(b.probability_each(), 0.99);
  EXPECT_DOUBLE_EQ(b.probability_both(), 0.99);
  // ...and a 0/1 cost whose failure rate is not its mean cost is an error, not a number.
  EXPECT_THROW(ComputeGuarantees(1.0, 0.1, 0.09, true, 500, 10000, 0.009, 0.001), BoundError);
  // The JSON says which it was.
  EXPECT_EQ(g.ToJson()["split"]["statements"], 2);
  EXPECT_EQ(b.ToJson()["split"]["statements"], 1);
  EXPECT_EQ(g.ToJson()["guaranteed_success"].get<double>(), 0.0);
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
  EXPECT_GE(r.c_bound, 0.13398606193442393179 - 1e-16);  // never below the exact root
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
