// The NES trainer on a synthetic cost with a known optimum, its resume, and
// its refusals. The cost is a quadratic over z mapped to [0, 1]:
// c(z) = min(1, |z - z*|^2 / S); under N(mu, diag sigma^2) its mean is
// (|mu - z*|^2 + sum sigma^2) / S (where the clip is negligible), so the
// Maurer objective J = E_P[c] + sqrt(R(KL(P))) has an optimum we find here by
// gradient descent, and the trainer must reach it.
#include "core/pacbayes/nes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/pacbayes/bounds.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

const Eigen::Vector2d kTarget(1.0, -0.5);
constexpr double kScale = 25.0;

std::vector<double> Quadratic(const std::vector<CostQuery>& q, const std::atomic<bool>*) {
  std::vector<double> c;
  for (const auto& x : q) c.push_back(std::min(1.0, (x.z - kTarget).squaredNorm() / kScale));
  return c;
}

// The Maurer objective in closed form.
double Objective(const Eigen::Vector2d& mu, const Eigen::Vector2d& lv, long long n, double delta) {
  return ((mu - kTarget).squaredNorm() + lv.array().exp().sum()) / kScale + std::sqrt(PacR(GaussianKlToStandard(mu, lv), n, delta));
}

// Its minimiser over (mu, log sigma^2), by plain gradient descent.
std::pair<Eigen::Vector2d, Eigen::Vector2d> Optimum(long long n, double delta) {
  const auto J = [&](const Eigen::Vector4d& p) { return Objective(p.head<2>(), p.tail<2>(), n, delta); };
  Eigen::Vector4d p = Eigen::Vector4d::Zero();
  for (int it = 0; it < 200000; ++it) {
    Eigen::Vector4d g;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector4d a = p, b = p;
      a[k] += 1e-6;
      b[k] -= 1e-6;
      g[k] = (J(a) - J(b)) / 2e-6;
    }
    p -= 0.5 * g;
  }
  return {p.head<2>(), p.tail<2>()};
}

TEST(NesTest, ReachesTheOptimumOfASyntheticBound) {
  NesConfig c;
  c.n_envs = 200;
  c.epochs = 500;
  c.seed = 3;
  const auto dir = test::OutputDir("nes_synthetic");
  NesTrainer t(2, c, dir);
  while (!t.done()) t.RunEpoch(Quadratic);
  const auto [mu_opt, lv_opt] = Optimum(c.n_envs, c.delta);
  // The optimum trades the quadratic against the KL: between the prior and z*, narrower than the prior.
  EXPECT_GT(mu_opt[0], 0.3);
  EXPECT_LT(mu_opt[0], 1.0);
  EXPECT_LT(lv_opt[0], -0.2);
  // The posterior of the last epochs, averaged (NES is noisy), is there.
  Eigen::Vector2d mu = Eigen::Vector2d::Zero(), lv = Eigen::Vector2d::Zero();
  for (int e = c.epochs - 50; e < c.epochs; ++e) {
    mu += t.history()[static_cast<std::size_t>(e)].mu / 50.0;
    lv += t.history()[static_cast<std::size_t>(e)].log_var / 50.0;
  }
  EXPECT_LT((mu - mu_opt).norm(), 0.08) << "mu " << mu.transpose() << ", optimum " << mu_opt.transpose();
  // The objective is flat in log sigma^2 near its optimum: the bound it gives is what counts.
  const double reached = Objective(mu, lv, c.n_envs, c.delta), best = Objective(mu_opt, lv_opt, c.n_envs, c.delta);
  const double prior = Objective(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), c.n_envs, c.delta);
  EXPECT_LT(reached - best, 0.02 * (prior - best)) << "objective " << reached << ", optimum " << best << ", prior " << prior
                                                   << "; log sigma^2 " << lv.transpose() << ", optimum " << lv_opt.transpose();
  EXPECT_LT((lv - lv_opt).cwiseAbs().maxCoeff(), 0.6) << "log sigma^2 " << lv.transpose() << ", optimum " << lv_opt.transpose();
  // The bound estimate improved on the prior's and the best epoch is recorded.
  EXPECT_GT(t.history()[static_cast<std::size_t>(t.best_epoch() - 1)].bound_estimate(), t.history().front().bound_estimate() + 0.02);
  const auto j = NesTrainer::Read(dir);
  EXPECT_EQ(j.at("best_epoch").get<int>(), t.best_epoch());
  EXPECT_EQ(j.at("epoch").get<int>(), c.epochs);
}

TEST(NesTest, AResumedRunFollowsTheUninterruptedOne) {
  NesConfig c;
  c.n_envs = 20;
  c.epochs = 12;
  c.fitness_shaping = true;
  const auto whole = test::OutputDir("nes_whole"), parts = test::OutputDir("nes_parts");
  NesTrainer a(2, c, whole, {{"prior", "synthetic"}});
  while (!a.done()) a.RunEpoch(Quadratic);
  {
    NesTrainer b(2, c, parts, {{"prior", "synthetic"}});
    for (int e = 0; e < 5; ++e) b.RunEpoch(Quadratic);
    std::atomic<bool> cancel{true};
    EXPECT_FALSE(b.RunEpoch(Quadratic, &cancel));
    EXPECT_EQ(b.epoch(), 5);
  }  // killed here: only posterior.json remains
  NesTrainer b(2, c, parts, {{"prior", "synthetic"}});
  EXPECT_EQ(b.epoch(), 5);
  while (!b.done()) b.RunEpoch(Quadratic);
  EXPECT_EQ(b.mu(), a.mu());
  EXPECT_EQ(b.log_var(), a.log_var());
  ASSERT_EQ(b.history().size(), a.history().size());
  for (std::size_t e = 0; e < a.history().size(); ++e) EXPECT_EQ(b.history()[e].empirical_cost, a.history()[e].empirical_cost) << e;
  EXPECT_EQ(b.best_epoch(), a.best_epoch());
}

TEST(NesTest, RefusesBadSettingsAndAnotherRunsFolder) {
  NesConfig c;
  c.n_envs = 0;  // settings are the command line's: usage errors
  EXPECT_THROW(NesTrainer(2, c, test::OutputDir("nes_bad")), UsageError);
  c.n_envs = 10;
  c.delta = 1.5;
  EXPECT_THROW(NesTrainer(2, c, test::OutputDir("nes_bad")), UsageError);
  c.delta = 0.009;
  c.epochs = 2;
  const auto dir = test::OutputDir("nes_other");
  NesTrainer(2, c, dir, {{"prior", "a"}}).RunEpoch(Quadratic);
  try {
    NesTrainer(2, c, dir, {{"prior", "b"}});
    ADD_FAILURE() << "another prior's folder was accepted";
  } catch (const UsageError& e) {  // the command asks for another run than the folder's
    EXPECT_NE(std::string(e.what()).find("another prior"), std::string::npos) << e.what();
  }
  c.lr_mu = 0.5;
  EXPECT_THROW(NesTrainer(2, c, dir, {{"prior", "a"}}), UsageError);
}

// A folder copied with its prior to another place (a kept result, another
// checkout) resumes: the prior is the one whose hash the folder names, at
// whatever path. Another hash is another prior, wherever it lies.
TEST(NesTest, AFolderMovedWithItsPriorResumesThere) {
  NesConfig c;
  c.n_envs = 10;
  c.epochs = 3;
  const auto dir = test::OutputDir("nes_moved");
  const nlohmann::json here{{"prior", "/old/place/prior"}, {"prior_hash", 7}, {"task", "push-easy"}};
  NesTrainer(2, c, dir, here).RunEpoch(Quadratic);
  nlohmann::json there = here;
  there["prior"] = "/new/place/prior";
  NesTrainer moved(2, c, dir, there);
  EXPECT_EQ(moved.epoch(), 1);
  EXPECT_EQ(moved.metadata().at("prior"), "/new/place/prior");  // it names the prior where it is now
  moved.RunEpoch(Quadratic);
  nlohmann::json written;
  std::ifstream(dir / "posterior.json") >> written;
  EXPECT_EQ(written.at("metadata").at("prior"), "/new/place/prior");  // and so does the file it writes
  EXPECT_EQ(written.at("epoch"), 2);
  nlohmann::json other = there;
  other["prior_hash"] = 8;
  EXPECT_THROW(NesTrainer(2, c, dir, other), UsageError);
  nlohmann::json other_task = there;
  other_task["task"] = "push-hard";
  EXPECT_THROW(NesTrainer(2, c, dir, other_task), UsageError);
}

// posterior.json names its prior as certificates do ("fnv1a64:" and 16 hex
// digits). A file written before that held the same hash as a number: it
// still resumes under today's metadata, from then on names the hash as a
// string, and still refuses another prior.
TEST(NesTest, AFileThatNamesItsPriorByANumberResumesAndThenNamesItByString) {
  NesConfig c;
  c.n_envs = 10;
  c.epochs = 3;
  const auto dir = test::OutputDir("nes_numeric_prior_hash");
  const std::uint64_t hash = 0x9bbd591d063e5d4dULL;
  const nlohmann::json old_style{{"prior", "/p/prior"}, {"prior_hash", hash}, {"task", "nav"}};
  NesTrainer(2, c, dir, old_style).RunEpoch(Quadratic);
  nlohmann::json written;
  std::ifstream(dir / "posterior.json") >> written;
  ASSERT_TRUE(written.at("metadata").at("prior_hash").is_number_unsigned());  // the old form, as such files hold it

  const nlohmann::json today{{"prior", "/p/prior"}, {"prior_hash", "fnv1a64:9bbd591d063e5d4d"}, {"task", "nav"}};
  NesTrainer resumed(2, c, dir, today);
  EXPECT_EQ(resumed.epoch(), 1);
  EXPECT_EQ(resumed.metadata().at("prior_hash"), "fnv1a64:9bbd591d063e5d4d");
  resumed.RunEpoch(Quadratic);
  std::ifstream(dir / "posterior.json") >> written;
  EXPECT_EQ(written.at("metadata").at("prior_hash"), "fnv1a64:9bbd591d063e5d4d");
  EXPECT_EQ(written.at("epoch"), 2);

  nlohmann::json other = today;
  other["prior_hash"] = "fnv1a64:9bbd591d063e5d4e";
  EXPECT_THROW(NesTrainer(2, c, dir, other), UsageError);
  EXPECT_EQ(WithHexPriorHash(old_style).at("prior_hash"), "fnv1a64:9bbd591d063e5d4d");
  EXPECT_EQ(WithHexPriorHash(today), today);
}

}  // namespace
// A damaged or hand-edited posterior.json is refused naming the file and the
// field, never half-read (fuzz_posterior found a missing key escaping as a
// JSON exception, and a best epoch beyond the history indexes past its end).
TEST(NesTest, DamagedPosteriorFilesAreRefusedNamingTheField) {
  NesConfig c;
  c.n_envs = 4;
  c.epochs = 2;
  const auto dir = test::OutputDir("nes_damaged");
  {
    NesTrainer t(2, c, dir);
    while (!t.done()) t.RunEpoch(Quadratic);
  }
  const auto file = dir / "posterior.json";
  const nlohmann::json good = NesTrainer::Read(dir);
  const auto refused = [&](nlohmann::json j, const std::string& needle) {
    std::ofstream(file) << j.dump();
    try {
      NesTrainer::Read(dir);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const NesError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_THROW(NesTrainer(2, c, dir), NesError);
  };
  nlohmann::json j = good;
  j["history"][0].erase("maurer");
  refused(j, "malformed");
  j = good;
  j["best_epoch"] = 99;
  refused(j, "best_epoch 99 is not one of its 2 epochs");
  j = good;
  j["log_var"] = {0.0, 0.0, 0.0};
  refused(j, "log_var has 3 dimensions, not 2");
  j = good;
  j["epoch"] = 7;
  refused(j, "epoch 7 but 2 epochs in its history");
  std::ofstream(file) << good.dump();
  EXPECT_NO_THROW(NesTrainer::Read(dir));
}

}  // namespace pac
