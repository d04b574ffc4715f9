// Both sample convergence estimators against simulation, on a synthetic task
// whose costs are known exactly. An environment is a threshold t ~ N(0, 1);
// a policy z (1-d) costs 1 in it when z > t. Under P = N(mu, sigma^2):
// - in environment t the expected cost is 1 - Phi((t - mu) / sigma), so the
//   empirical cost C_S(P) of N sampled environments is known;
// - over environments it is C_D(P) = Phi(mu / sqrt(1 + sigma^2)).
// With delta = delta' = 0.2 (large, so that a wrong bound would show):
// C_bar >= C_S must hold in at least 1 - delta' of repetitions, and the final
// bound C_bound >= C_D in at least 1 - delta - delta'.
#include "core/pacbayes/estimator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/pacbayes/bounds.h"
#include "core/util/rng.h"

namespace pac {
namespace {

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

struct Coverage {
  double sample_step = 0.0;  // share of repetitions with C_bar >= C_S
  double final_bound = 0.0;  // share with C_bound >= C_D
};

// `count_as`: the sample count given to the Chernoff step (the plan's own, or a wrong one to show the test's power).
Coverage Simulate(Estimator estimator, long long n, long long samples, int repetitions, bool wrong_count = false) {
  const double mu = 0.4, log_var = std::log(0.5), sigma = std::exp(0.5 * log_var);
  const Eigen::VectorXd m = Eigen::VectorXd::Constant(1, mu), lv = Eigen::VectorXd::Constant(1, log_var);
  const double kl = GaussianKlToStandard(m, lv);
  const double c_d = Phi(mu / std::sqrt(1.0 + sigma * sigma));
  int sample_ok = 0, final_ok = 0;
  for (int r = 0; r < repetitions; ++r) {
    Rng env_rng(DeriveSeed(77, static_cast<std::uint64_t>(r), HashString("synthetic-envs")));
    std::vector<double> t(static_cast<std::size_t>(n));
    double c_s = 0.0;
    for (auto& ti : t) {
      ti = env_rng.Normal();
      c_s += (1.0 - Phi((ti - mu) / sigma)) / static_cast<double>(n);
    }
    EstimatorPlan plan{estimator, n, samples, static_cast<std::uint64_t>(r)};
    double cost = 0.0;
    for (long long k = 0; k < plan.rollouts(); ++k) {
      const CostQuery q = plan.Query(k, m, lv);
      cost += q.z[0] > t[static_cast<std::size_t>(q.env)] ? 1.0 : 0.0;
    }
    const double c_hat = cost / static_cast<double>(plan.rollouts());
    const long long counted = wrong_count ? plan.rollouts() : plan.bound_samples();
    const BoundReport b = ComputeBounds(kl, c_hat, n, counted, 0.2, 0.2);
    sample_ok += b.c_bar >= c_s ? 1 : 0;
    final_ok += b.c_bound >= c_d ? 1 : 0;
  }
  return {sample_ok / static_cast<double>(repetitions), final_ok / static_cast<double>(repetitions)};
}

TEST(EstimatorTest, PlansCoverEveryEnvironmentAsTheirEstimatorSays) {
  const Eigen::VectorXd mu = Eigen::VectorXd::Zero(2), lv = Eigen::VectorXd::Zero(2);
  const EstimatorPlan ind{Estimator::kIndependent, 3, 4, 1}, paper{Estimator::kPaper, 3, 4, 1};
  EXPECT_EQ(ind.rollouts(), 12);
  EXPECT_EQ(ind.bound_samples(), 12);
  EXPECT_EQ(paper.bound_samples(), 4);
  // Independent: every rollout its own z; paper: policy l the same z in all N environments.
  EXPECT_EQ(ind.Query(5, mu, lv).env, 1);
  EXPECT_NE(ind.Query(4, mu, lv).z, ind.Query(5, mu, lv).z);
  EXPECT_EQ(paper.Query(4, mu, lv).env, 1);
  EXPECT_EQ(paper.Query(3, mu, lv).z, paper.Query(5, mu, lv).z);
  EXPECT_NE(paper.Query(2, mu, lv).z, paper.Query(3, mu, lv).z);
  EXPECT_EQ(ind.Query(7, mu, lv).z, ind.Query(7, mu, lv).z);  // a function of k alone: resumable
  EXPECT_EQ(ParseEstimator("paper"), Estimator::kPaper);
  EXPECT_THROW(ParseEstimator("bootstrap"), BoundError);
}

TEST(EstimatorTest, BothEstimatorsBoundsHoldAsOftenAsTheirConfidenceSays) {
  for (const Estimator e : {Estimator::kIndependent, Estimator::kPaper}) {
    for (const long long samples : {2, 5, 20}) {
      const Coverage c = Simulate(e, e == Estimator::kPaper ? 50 : 20, samples, 400);
      EXPECT_GE(c.sample_step, 0.8) << EstimatorName(e) << " " << samples << ": C_bar >= C_S in " << c.sample_step;
      EXPECT_GE(c.final_bound, 0.6) << EstimatorName(e) << " " << samples << ": C_bound >= C_D in " << c.final_bound;
    }
  }
}

TEST(EstimatorTest, CountingThePapersCorrelatedRolloutsAsIndependentWouldShow) {
  // The paper's N L rollouts share L latents: counted as N L samples, C_bar falls below C_S too often.
  const Coverage c = Simulate(Estimator::kPaper, 50, 2, 400, /*wrong_count=*/true);
  EXPECT_LT(c.sample_step, 0.8) << "the coverage test cannot tell a wrong sample count: " << c.sample_step;
}

}  // namespace
}  // namespace pac
