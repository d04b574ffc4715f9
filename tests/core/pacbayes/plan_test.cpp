// The guarantee planner against direct evaluation of the bound: its N
// reaches the target and N - 1 does not, its guarantees are
// ComputeGuarantees' to the bit, and a target beyond what any N gives is
// said to be so.
#include "core/pacbayes/plan.h"

#include <gtest/gtest.h>

namespace pac {
namespace {

// Direct evaluation, with the bound's own function: the independent estimator's N m samples.
Guarantees Direct(const PlanInputs& in, long long n) {
  return ComputeGuarantees(in.kl, in.emp_failure, in.emp_cost, in.costs_binary, n, n * in.samples_per_env, in.delta, in.delta_prime);
}

TEST(PlanTest, TheAnswerReachesTheTargetAndOneLessDoesNot) {
  PlanInputs grasp;  // about the paper's grasp posterior: KL of a few nats, 4 % failures, m = 20
  grasp.kl = 3.1;
  grasp.emp_failure = grasp.emp_cost = 0.042;
  grasp.samples_per_env = 20;
  for (const double target : {0.5, 0.85, 0.88, 0.9, 0.93}) {
    SCOPED_TRACE(target);
    const PlanAnswer a = PlanEnvironments(grasp, {PlanTarget::Kind::kSuccess, target});
    ASSERT_TRUE(a.reachable);
    EXPECT_GE(Direct(grasp, a.n_envs).guaranteed_success(), target);
    if (a.n_envs > 1) {
      EXPECT_LT(Direct(grasp, a.n_envs - 1).guaranteed_success(), target);
    }
    EXPECT_EQ(a.at.guaranteed_success(), Direct(grasp, a.n_envs).guaranteed_success());  // the bound's code, not a copy
    EXPECT_EQ(a.at.n_envs, a.n_envs);
    EXPECT_EQ(a.at.samples, a.n_envs * 20);
  }
  // A higher target needs more environments.
  EXPECT_LT(PlanEnvironments(grasp, {PlanTarget::Kind::kSuccess, 0.88}).n_envs, PlanEnvironments(grasp, {PlanTarget::Kind::kSuccess, 0.93}).n_envs);
  // More samples per environment tighten C_bar: never more environments.
  PlanInputs more = grasp;
  more.samples_per_env = 200;
  EXPECT_LE(PlanEnvironments(more, {PlanTarget::Kind::kSuccess, 0.9}).n_envs, PlanEnvironments(grasp, {PlanTarget::Kind::kSuccess, 0.9}).n_envs);
}

TEST(PlanTest, ACostTargetOfATaskWithTwoStatementsUsesHalfOfEachDelta) {
  PlanInputs push;
  push.kl = 1.2;
  push.emp_failure = 0.03;
  push.emp_cost = 0.08;
  push.costs_binary = false;
  const PlanAnswer a = PlanEnvironments(push, {PlanTarget::Kind::kCost, 0.12});
  ASSERT_TRUE(a.reachable);
  EXPECT_LE(Direct(push, a.n_envs).cost_bound(), 0.12);
  EXPECT_GT(Direct(push, a.n_envs - 1).cost_bound(), 0.12);
  EXPECT_DOUBLE_EQ(a.at.delta_each, 0.0045);
  // The same rates as one statement (all of delta) would need fewer environments.
  PlanInputs one = push;
  one.costs_binary = true;
  one.emp_failure = one.emp_cost = 0.08;
  const PlanAnswer b = PlanEnvironments(one, {PlanTarget::Kind::kCost, 0.12});
  EXPECT_LT(b.n_envs, a.n_envs);
}

TEST(PlanTest, ATargetBeyondTheEmpiricalRateIsReachedAtNoN) {
  PlanInputs in;
  in.kl = 2.0;
  in.emp_failure = in.emp_cost = 0.05;
  const PlanAnswer a = PlanEnvironments(in, {PlanTarget::Kind::kSuccess, 0.95});
  EXPECT_FALSE(a.reachable);
  EXPECT_TRUE(a.beyond_limit);
  EXPECT_DOUBLE_EQ(a.limit, 0.95);
  EXPECT_LT(a.at.guaranteed_success(), 0.95);  // the best at the largest N searched, short of the limit
  // Below the limit but past the N searched: not reachable, not beyond the limit.
  const PlanAnswer b = PlanEnvironments(in, {PlanTarget::Kind::kSuccess, 0.94}, 100);
  EXPECT_FALSE(b.reachable);
  EXPECT_FALSE(b.beyond_limit);
  EXPECT_EQ(b.n_envs, 100);
  EXPECT_TRUE(PlanEnvironments(in, {PlanTarget::Kind::kSuccess, 0.94}).reachable);
}

TEST(PlanTest, TheCurveRisesWithNAndBadInputsAreNamed) {
  PlanInputs in;
  in.kl = 5.0;
  in.emp_failure = in.emp_cost = 0.1;
  const auto curve = PlanCurve(in, 10, 100000, 40);
  ASSERT_GE(curve.size(), 30u);
  EXPECT_EQ(curve.front().n_envs, 10);
  EXPECT_EQ(curve.back().n_envs, 100000);
  for (std::size_t i = 1; i < curve.size(); ++i) {
    EXPECT_GT(curve[i].n_envs, curve[i - 1].n_envs);
    EXPECT_GE(curve[i].guaranteed_success, curve[i - 1].guaranteed_success) << curve[i].n_envs;
    EXPECT_LT(curve[i].guaranteed_success, 0.9);
  }
  EXPECT_EQ(PlanRollouts(500, 20, 50), 50 * 1000 + 10000);
  EXPECT_THROW(PlanEnvironments(in, {PlanTarget::Kind::kSuccess, 1.0}), BoundError);
  EXPECT_THROW(PlanEnvironments(in, {PlanTarget::Kind::kSuccess, 0.0}), BoundError);
  PlanInputs bad = in;
  bad.samples_per_env = 0;
  EXPECT_THROW(PlanEnvironments(bad, {PlanTarget::Kind::kSuccess, 0.5}), BoundError);
  bad = in;
  bad.emp_failure = 1.5;
  EXPECT_THROW(PlanEnvironments(bad, {PlanTarget::Kind::kSuccess, 0.5}), BoundError);
  bad = in;
  bad.delta = 0.0;
  EXPECT_THROW(PlanEnvironments(bad, {PlanTarget::Kind::kSuccess, 0.5}), BoundError);
}

}  // namespace
}  // namespace pac
