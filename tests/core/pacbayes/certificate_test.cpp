// The certificate as data: it reads back what it wrote, recomputes its
// bounds from its counts and says which number differs when one was edited,
// states the most conservative of its attempts, and names posteriors by a
// hash that one changed bit changes.
#include "core/pacbayes/certificate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pac {
namespace {

BoundAttempt Attempt(long long failures, double cost_sum, std::uint64_t seed, const Certificate& c) {
  BoundAttempt a;
  a.estimator = "independent";
  a.samples = 4;
  a.seed = seed;
  a.rollouts = c.n_envs * 4;
  a.failures = failures;
  a.cost_sum = cost_sum;
  a.finished = "2026-12-16T17:00:00Z";
  const double n = static_cast<double>(a.rollouts);
  a.guarantees = ComputeGuarantees(c.kl, failures / n, cost_sum / n, c.costs_binary, c.n_envs, a.rollouts, 0.009, 0.001);
  return a;
}

Certificate PushCertificate() {
  Certificate c;
  c.task = "push-easy";
  c.task_options = {{"objects", ""}, {"object_scale", 1.0}, {"config_file", ""}};
  c.task_options_hash = "fnv1a64:0000000000000001";
  c.prior_path = "/tmp/prior";
  c.prior_hash = "fnv1a64:0000000000000002";
  c.posterior_path = "/tmp/posterior";
  c.posterior_epoch = 3;
  c.posterior_hash = "fnv1a64:0000000000000003";
  c.n_envs = 500;
  c.train_stream = 1;
  c.kl = 0.4;
  c.costs_binary = false;
  c.software_version = "0.1.0";
  c.created = "2026-12-16T17:00:00Z";
  c.attempts.push_back(Attempt(40, 25.5, 7, c));
  return c;
}

TEST(CertificateTest, ReadsBackWhatItWroteAndRecomputes) {
  const Certificate c = PushCertificate();
  const Certificate back = Certificate::FromJson(nlohmann::json::parse(c.ToJson().dump()));
  EXPECT_EQ(back.ToJson(), c.ToJson());
  EXPECT_TRUE(Recompute(back).empty());
  EXPECT_EQ(back.attempts[0].guarantees.guaranteed_success(), c.attempts[0].guarantees.guaranteed_success());
  EXPECT_DOUBLE_EQ(back.probability_both(), 0.99);
}

TEST(CertificateTest, AnEditedNumberIsNamed) {
  nlohmann::json j = PushCertificate().ToJson();
  j["attempts"][0]["result"]["failure"]["c_bound"] = 0.01;  // a better guarantee than the counts give
  auto problems = Recompute(Certificate::FromJson(j));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("C_bound (failure)"), std::string::npos) << problems[0];
  // More failures than rollouts, or a KL edited after the bound.
  j = PushCertificate().ToJson();
  j["attempts"][0]["failures"] = 5000;
  EXPECT_FALSE(Recompute(Certificate::FromJson(j)).empty());
  j = PushCertificate().ToJson();
  j["kl"] = 0.1;
  problems = Recompute(Certificate::FromJson(j));
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].find("the KL"), std::string::npos) << problems[0];
  // A malformed file is an error that says so.
  j = PushCertificate().ToJson();
  j["attempts"][0].erase("cost_sum");
  EXPECT_THROW(Certificate::FromJson(j), BoundError);
  EXPECT_THROW(Certificate::FromJson(nlohmann::json{{"format", "something-else"}}), BoundError);
  // What fuzz_certificate found: a format that is not a string, and a float
  // where an integer belongs (converted with undefined behaviour before).
  EXPECT_THROW(Certificate::FromJson(nlohmann::json{{"format", 7}}), BoundError);
  j = PushCertificate().ToJson();
  j["attempts"][0]["seed"] = 1.83142e22;
  EXPECT_THROW(Certificate::FromJson(j), BoundError);
  j["attempts"][0]["seed"] = -3;
  EXPECT_THROW(Certificate::FromJson(j), BoundError);
  j["attempts"][0]["seed"] = 3;
  EXPECT_EQ(Certificate::FromJson(j).attempts[0].seed, 3u);
}

TEST(CertificateTest, StatesTheMostConservativeOfItsAttempts) {
  Certificate c = PushCertificate();
  const double first = c.guaranteed_success();
  // A rerun with another seed that came out better does not replace the first...
  c.attempts.push_back(Attempt(20, 12.0, 8, c));
  EXPECT_GT(c.attempts[1].guarantees.guaranteed_success(), first);
  EXPECT_EQ(c.guaranteed_success(), first);
  EXPECT_EQ(c.stated(), 0);
  // ...and one that came out worse is what the certificate states.
  c.attempts.push_back(Attempt(60, 40.0, 9, c));
  EXPECT_LT(c.guaranteed_success(), first);
  EXPECT_EQ(c.stated(), 2);
  EXPECT_EQ(c.cost_bound(), c.attempts[2].guarantees.cost_bound());
  EXPECT_TRUE(Recompute(c).empty());
  EXPECT_EQ(c.ToJson()["statement"]["attempts"], 3);
}

TEST(CertificateTest, RolloutCountsRefuseWhatABoundMustNotCount) {
  RolloutCounts c;
  c.Add(0, 0.0, 0.0, false);
  c.Add(1, 0.05, 1.0, false);  // a near miss: it failed, at a small cost
  c.Add(2, 1.0, 1.0, false);
  EXPECT_EQ(c.rollouts, 3);
  EXPECT_EQ(c.failures, 2);
  EXPECT_DOUBLE_EQ(c.cost_sum, 1.05);
  const auto refused = [&](double cost, double failure, bool binary) {
    try {
      c.Add(7, cost, failure, binary);
    } catch (const BoundError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refused(1.5, 1.0, false).find("rollout 7 has cost 1.5"), std::string::npos);
  EXPECT_NE(refused(-0.1, 0.0, false).find("outside [0, 1]"), std::string::npos);
  // A rollout that never finished reads as NaN (the MPI gather's and the pool's missing ones): never counted as anything.
  EXPECT_NE(refused(std::nan(""), 1.0, false).find("did not finish"), std::string::npos);
  EXPECT_NE(refused(0.0, std::nan(""), false).find("not 0 or 1"), std::string::npos);
  EXPECT_NE(refused(0.5, 0.5, false).find("not 0 or 1"), std::string::npos);
  EXPECT_NE(refused(0.3, 1.0, true).find("costs are 0 or 1"), std::string::npos);
  EXPECT_EQ(c.rollouts, 3) << "a refused rollout changed the counts";
  EXPECT_EQ(c.failures, 2);
}

TEST(CertificateTest, PosteriorHashAndDefaultSeedTellPosteriorsApart) {
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(5), lv = Eigen::VectorXd::Zero(5);
  const std::string h0 = PosteriorHash(mu, lv);
  EXPECT_EQ(h0.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(h0.size(), 8u + 16u);
  EXPECT_EQ(PosteriorHash(mu, lv), h0);
  lv[4] = std::nextafter(0.0, 1.0);  // one bit
  const std::string h1 = PosteriorHash(mu, lv);
  EXPECT_NE(h1, h0);
  EXPECT_NE(DefaultBoundSeed(h0), DefaultBoundSeed(h1));
  EXPECT_EQ(DefaultBoundSeed(h0), DefaultBoundSeed(h0));
  // mu and log sigma^2 are not interchangeable.
  Eigen::VectorXd a = Eigen::VectorXd::Zero(2), b = Eigen::VectorXd::Zero(2);
  a[0] = 1.0;
  EXPECT_NE(PosteriorHash(a, b), PosteriorHash(b, a));
}

}  // namespace
}  // namespace pac
