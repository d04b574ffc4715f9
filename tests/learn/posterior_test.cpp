// PAC-Bayes fine-tuning end to end, as a user runs it: the real binary on a
// real (small) push prior: train-posterior, its resume, bound --posterior by
// both estimators, eval and its table; and the errors a user can make.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "tests/support/test_paths.h"

namespace pac {
namespace {

using test::ReadJson;
using test::RunPacstudio;

// A folder with a small push prior of its own (CTest runs each test in its own process, in parallel).
std::filesystem::path PriorIn(const std::string& name) {
  const auto dir = test::OutputDir(name);
  std::string error;
  EXPECT_FALSE(test::TrainSmallPrior(dir, "push-easy", 3, &error).empty()) << error;
  return dir;
}

TEST(PosteriorTest, FineTunesResumesBoundsAndEvaluates) {
  const auto dir = PriorIn("posterior_run");
  const std::string prior = (dir / "prior").string();
  const auto whole = dir / "whole", parts = dir / "parts";
  const std::string common = "train-posterior --task push-easy --checkpoint '" + prior + "' --n-envs 4 --threads 2 --json ";
  auto r = RunPacstudio(common + "--epochs 3 --out '" + whole.string() + "'", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("epoch   3/3"), std::string::npos) << r.err;
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_GE(out.at("best_epoch").get<int>(), 1);
  // Stopped after one epoch, then run again to three: the same posterior.
  ASSERT_EQ(RunPacstudio(common + "--epochs 1 --out '" + parts.string() + "'", "env -u DISPLAY").exit_code, 0);
  ASSERT_EQ(RunPacstudio(common + "--epochs 3 --out '" + parts.string() + "'", "env -u DISPLAY").exit_code, 0);
  const auto a = ReadJson(whole / "posterior.json"), b = ReadJson(parts / "posterior.json");
  EXPECT_EQ(a.at("mu"), b.at("mu"));
  EXPECT_EQ(a.at("log_var"), b.at("log_var"));
  EXPECT_EQ(a.at("history").size(), 3u);
  EXPECT_EQ(a.at("metadata").at("train_stream").get<int>(), 1);
  // The final bound by both estimators: each names itself, the paper's counts L policies.
  r = RunPacstudio("bound --posterior '" + whole.string() + "' --samples 2 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ind = nlohmann::json::parse(r.out);
  EXPECT_EQ(ind.at("estimator"), "independent");
  EXPECT_EQ(ind.at("rollouts").get<int>(), 8);
  EXPECT_EQ(ind.at("result").at("bound_samples").get<int>(), 8);
  const double g = ind.at("result").at("guaranteed_success").get<double>();
  EXPECT_GT(g, 0.0);
  EXPECT_LT(g, 1.0 - ind.at("result").at("emp_cost").get<double>());  // the guarantee is below what training saw
  r = RunPacstudio("bound --posterior '" + whole.string() + "' --samples 3 --estimator paper --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto paper = nlohmann::json::parse(r.out);
  EXPECT_EQ(paper.at("estimator"), "paper");
  EXPECT_EQ(paper.at("rollouts").get<int>(), 12);
  EXPECT_EQ(paper.at("result").at("bound_samples").get<int>(), 3);
  // A finished estimate is not redone: the file answers.
  r = RunPacstudio("bound --posterior '" + whole.string() + "' --samples 2 --json", "env -u DISPLAY");
  EXPECT_EQ(nlohmann::json::parse(r.out).at("result"), ind.at("result"));
  // eval: prior and posterior on test environments, the table with the guarantee.
  r = RunPacstudio("eval --posterior '" + whole.string() + "' --envs 0:4 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev.at("test_stream").get<int>(), 2);
  EXPECT_EQ(ev.at("bound").at("estimator"), "independent");
  std::ifstream md(whole / "results.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| task | N | 1 - C_bound | prior success | posterior success |"), std::string::npos) << table;
  EXPECT_NE(table.find("| push-easy | 4 | "), std::string::npos) << table;
  // hard-envs: the Samples view's K prior and K posterior policies in every
  // test environment, hardest for the prior first; the table names the command that opens it.
  r = RunPacstudio("hard-envs --posterior '" + whole.string() + "' --envs 0:4 --samples 3 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto hard = nlohmann::json::parse(r.out);
  const auto& envs = hard.at("envs");
  ASSERT_EQ(envs.size(), 4u);
  std::set<long long> seen;
  int prior_sum = 0, posterior_sum = 0;
  for (std::size_t i = 0; i < envs.size(); ++i) {
    const int p = envs[i].at("prior_successes").get<int>(), q = envs[i].at("posterior_successes").get<int>();
    EXPECT_GE(p, 0);
    EXPECT_LE(p, 3);
    EXPECT_GE(q, 0);
    EXPECT_LE(q, 3);
    prior_sum += p;
    posterior_sum += q;
    seen.insert(envs[i].at("env").get<long long>());
    if (i == 0) continue;
    const int p0 = envs[i - 1].at("prior_successes").get<int>(), q0 = envs[i - 1].at("posterior_successes").get<int>();
    EXPECT_TRUE(p0 < p || (p0 == p && q0 >= q)) << "not hardest first: " << envs.dump();
  }
  EXPECT_EQ(seen, (std::set<long long>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(hard.at("prior_success").get<double>(), prior_sum / 12.0);
  EXPECT_DOUBLE_EQ(hard.at("posterior_success").get<double>(), posterior_sum / 12.0);
  r = RunPacstudio("hard-envs --posterior '" + whole.string() + "' --envs 0:4 --samples 3 --top 1", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string e0 = std::to_string(envs[0].at("env").get<long long>());
  EXPECT_NE(r.out.find("| " + e0 + " | " + std::to_string(envs[0].at("prior_successes").get<int>()) + " / 3 | " +
                       std::to_string(envs[0].at("posterior_successes").get<int>()) + " / 3 |"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("| " + std::to_string(envs[1].at("env").get<long long>()) + " | "), std::string::npos) << "--top 1 printed more rows: " << r.out;
  EXPECT_NE(r.out.find("pacstudio gui --task push-easy --seed 2 --env " + e0 + " --posterior"), std::string::npos) << r.out;
}

TEST(PosteriorTest, BadInputsAreNamed) {
  const auto dir = PriorIn("posterior_bad");
  const std::string prior = (dir / "prior").string();
  const auto d = dir / "bad";
  auto r = RunPacstudio("train-posterior --task grasp --checkpoint '" + prior + "' --n-envs 4 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a push-easy prior, not grasp"), std::string::npos) << r.err;
  r = RunPacstudio("train-posterior --checkpoint '" + prior + "' --n-envs 0 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("N = 0"), std::string::npos) << r.err;
  r = RunPacstudio("train-posterior --checkpoint '" + (dir / "no-prior").string() + "' --n-envs 4 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-prior/prior.json"), std::string::npos) << r.err;
  ASSERT_EQ(RunPacstudio("train-posterior --checkpoint '" + prior + "' --n-envs 2 --epochs 1 --out '" + d.string() + "'", "env -u DISPLAY").exit_code, 0);
  r = RunPacstudio("bound --posterior '" + d.string() + "' --samples 0", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--samples 0"), std::string::npos) << r.err;
  r = RunPacstudio("bound --posterior '" + d.string() + "' --samples 2 --delta 1.5", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("delta = 1.5"), std::string::npos) << r.err;
  r = RunPacstudio("eval --posterior '" + d.string() + "' --task nav --envs 0:2", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a push-easy posterior, not nav"), std::string::npos) << r.err;
  r = RunPacstudio("hard-envs --posterior '" + d.string() + "' --task grasp --envs 0:2", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a push-easy posterior, not grasp"), std::string::npos) << r.err;
  r = RunPacstudio("hard-envs --posterior '" + d.string() + "' --envs 3:1", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("3:1"), std::string::npos) << r.err;
  // The same folder with other settings is another run: refused, named.
  r = RunPacstudio("train-posterior --checkpoint '" + prior + "' --n-envs 3 --epochs 2 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("other settings"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pac
