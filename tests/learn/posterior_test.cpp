// PAC-Bayes fine-tuning end to end, as a user runs it: the real binary on a
// real (small) push prior: train-posterior, its resume, bound --posterior by
// both estimators, eval and its table; and the errors a user can make.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <set>
#include <utility>
#include <vector>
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
  EXPECT_GE(g, 0.0);
  EXPECT_LT(g, 1.0 - ind.at("result").at("emp_failure").get<double>());  // the guarantee is below what training saw
  // Push's cost is continuous: both bounds, the success one from the failures.
  EXPECT_FALSE(ind.at("result").at("costs_binary").get<bool>());
  EXPECT_LE(ind.at("result").at("cost_bound").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(ind.at("result").at("probability_both").get<double>(), 0.99);
  r = RunPacstudio("bound --posterior '" + whole.string() + "' --samples 3 --estimator paper --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto paper = nlohmann::json::parse(r.out);
  EXPECT_EQ(paper.at("estimator"), "paper");
  EXPECT_EQ(paper.at("rollouts").get<int>(), 12);
  EXPECT_EQ(paper.at("result").at("bound_samples").get<int>(), 3);
  // A finished estimate is not redone: the certificate answers.
  r = RunPacstudio("bound --posterior '" + whole.string() + "' --samples 2 --json", "env -u DISPLAY");
  EXPECT_EQ(nlohmann::json::parse(r.out).at("result"), ind.at("result"));
  // eval: prior and posterior on test environments, the table with the guarantee.
  r = RunPacstudio("eval --posterior '" + whole.string() + "' --envs 0:4 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev.at("test_stream").get<int>(), 2);
  EXPECT_TRUE(ev.at("guarantee").at("verified").get<bool>()) << ev.at("guarantee").dump();
  // Both estimates are attempts of one certificate; it states the weaker (the paper's, from L = 3 policies).
  EXPECT_EQ(ev.at("guarantee").at("attempts"), 2);
  const bool paper_weaker = paper.at("result").at("guaranteed_success").get<double>() < g;
  EXPECT_EQ(ev.at("guarantee").at("estimator"), paper_weaker ? "paper" : "independent");
  EXPECT_DOUBLE_EQ(ev.at("guarantee").at("guaranteed_success").get<double>(),
                   std::min(g, paper.at("result").at("guaranteed_success").get<double>()));
  for (const char* key : {"prior_mean_cost", "posterior_mean_cost"}) EXPECT_TRUE(ev.at(key).is_number()) << key;
  std::ifstream md(whole / "results.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| task | N | guaranteed success (1 - C_bound of failures) | cost bound (C_bound of costs) | prior success | posterior success |"),
            std::string::npos)
      << table;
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
  EXPECT_EQ(hard.at("stream"), 2);
  // Policy by policy: each row's outcomes are its counts, and each policy's successes over the rows are the latent share's.
  std::vector<long long> by_policy(3, 0);
  for (const auto& e : envs) {
    const auto won = e.at("prior_outcomes").get<std::vector<bool>>();
    ASSERT_EQ(won.size(), 3u);
    EXPECT_EQ(std::count(won.begin(), won.end(), true), e.at("prior_successes").get<int>());
    EXPECT_EQ(e.at("posterior_outcomes").size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) by_policy[k] += won[k] ? 1 : 0;
  }
  const auto& share = hard.at("latent_share").at("prior");
  EXPECT_EQ(share.at("successes").get<std::vector<long long>>(), by_policy);
  EXPECT_EQ(share.at("environments"), 4);
  EXPECT_GT(share.at("p_value").get<double>(), 0.0);
  EXPECT_LE(share.at("p_value").get<double>(), 1.0);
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
  EXPECT_NE(r.out.find("The prior's 3 policies, each one latent in every environment, "), std::string::npos) << r.out;
  const auto counts = hard.at("latent_share").at("prior").at("successes").get<std::vector<long long>>();
  const auto [lo, hi] = std::minmax_element(counts.begin(), counts.end());
  EXPECT_NE(r.out.find(*lo == *hi ? "every environment, all succeed in " + std::to_string(*lo) + " of the 4;"
                                  : "every environment, succeed in " + std::to_string(*lo) + " to " + std::to_string(*hi) + " of the 4;"),
            std::string::npos)
      << r.out;
  // On the validation stream (where settings are chosen), and the command that opens its hardest names that stream.
  r = RunPacstudio("hard-envs --posterior '" + whole.string() + "' --envs 0:2 --samples 2 --seed 3 --top 1", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Over the 2 validation environments"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pacstudio gui --task push-easy --seed 3 --env "), std::string::npos) << r.out;
}

// train-posterior on N environments for some epochs, as a user runs it.
void FineTune(const std::string& prior, const std::filesystem::path& post, int n_envs, int epochs) {
  const auto r = RunPacstudio("train-posterior --checkpoint '" + prior + "' --n-envs " + std::to_string(n_envs) + " --epochs " +
                                  std::to_string(epochs) + " --threads 2 --out '" + post.string() + "'",
                              "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Edits a JSON file the binary wrote, as a user with an editor would.
void Edit(const std::filesystem::path& file, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = ReadJson(file);
  edit(j);
  std::ofstream(file) << j.dump(1);
}

TEST(PosteriorTest, CertificateTiesTheGuaranteeToItsPosterior) {
  const auto dir = PriorIn("posterior_certificate");
  const std::string prior = (dir / "prior").string();
  const auto post = dir / "post";
  ASSERT_NO_FATAL_FAILURE(FineTune(prior, post, 3, 2));
  auto r = RunPacstudio("bound --posterior '" + post.string() + "' --samples 2 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto first = nlohmann::json::parse(r.out);
  const auto cert = ReadJson(post / "certificate.json");
  EXPECT_EQ(cert.at("format"), "pacstudio-certificate-1");
  EXPECT_EQ(cert.at("task"), "push-easy");
  EXPECT_FALSE(cert.at("costs_binary").get<bool>());
  EXPECT_EQ(cert.at("training_environments").at("stream"), 1);
  EXPECT_EQ(cert.at("training_environments").at("indices"), (nlohmann::json{0, 3}));
  const auto posterior_json = ReadJson(post / "posterior.json");
  EXPECT_EQ(cert.at("posterior").at("epoch"), posterior_json.at("best_epoch"));
  EXPECT_EQ(cert.at("prior").at("hash").get<std::string>().rfind("fnv1a64:", 0), 0u);
  EXPECT_FALSE(cert.at("software").at("version").get<std::string>().empty());
  EXPECT_FALSE(cert.at("task_options_hash").get<std::string>().empty());
  ASSERT_EQ(cert.at("attempts").size(), 1u);
  const auto& a = cert.at("attempts")[0];
  EXPECT_EQ(a.at("rollouts"), 6);
  EXPECT_NE(a.at("seed").get<std::uint64_t>(), 0u) << "the default seed comes from the posterior's hash";
  EXPECT_GE(a.at("failures").get<long long>(), 0);
  EXPECT_NEAR(a.at("result").at("emp_failure").get<double>(), a.at("failures").get<double>() / 6.0, 1e-15);
  // An untouched certificate verifies.
  r = RunPacstudio("verify '" + post.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("verifies"), std::string::npos) << r.out;
  // Another seed is another attempt: kept beside the first, and the certificate states the weaker.
  r = RunPacstudio("bound --posterior '" + post.string() + "' --samples 2 --seed 5 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto second = nlohmann::json::parse(r.out);
  EXPECT_EQ(second.at("attempt"), 2);
  const auto both = ReadJson(post / "certificate.json");
  ASSERT_EQ(both.at("attempts").size(), 2u);
  EXPECT_EQ(both.at("attempts")[0], a) << "a rerun replaced the first attempt";
  EXPECT_DOUBLE_EQ(both.at("statement").at("guaranteed_success").get<double>(),
                   std::min(first.at("result").at("guaranteed_success").get<double>(), second.at("result").at("guaranteed_success").get<double>()));
  // The posterior changed after the bound (an edited file): every verb that shows a guarantee shows none, and says why.
  const auto saved = ReadJson(post / "posterior.json");
  Edit(post / "posterior.json", [](nlohmann::json& j) { j["best"]["mu"][0] = j["best"]["mu"][0].get<double>() + 0.25; });
  r = RunPacstudio("verify '" + post.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the posterior's hash differs"), std::string::npos) << r.err;
  r = RunPacstudio("eval --posterior '" + post.string() + "' --envs 0:2 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ev = nlohmann::json::parse(r.out);
  EXPECT_FALSE(ev.at("guarantee").at("verified").get<bool>());
  EXPECT_FALSE(ev.at("guarantee").contains("guaranteed_success"));
  EXPECT_NE(ev.at("guarantee").at("problems").dump().find("the posterior's hash differs"), std::string::npos);
  std::ifstream md(post / "results.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| push-easy | 3 | - | - |"), std::string::npos) << table;
  EXPECT_NE(table.find("No guarantee is shown: the posterior's hash differs"), std::string::npos) << table;
  // Restored, it verifies again; a bound edited in the certificate does not recompute.
  std::ofstream(post / "posterior.json") << saved.dump(1);
  EXPECT_EQ(RunPacstudio("verify '" + post.string() + "'", "env -u DISPLAY").exit_code, 0);
  // The run's folder moved (as docs/results ships one): the prior the files name is gone, and the one
  // beside the posterior, with the same bytes, is the one used; changed bytes there are not.
  {
    const auto moved = dir / "moved";
    std::filesystem::create_directories(moved);
    std::filesystem::copy(dir / "prior", moved / "prior", std::filesystem::copy_options::recursive);
    std::filesystem::copy(post, moved / "post", std::filesystem::copy_options::recursive);
    std::filesystem::rename(dir / "prior", dir / "prior.away");
    r = RunPacstudio("verify '" + (moved / "post").string() + "'", "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = RunPacstudio("eval --posterior '" + (moved / "post").string() + "' --envs 0:2 --json", "env -u DISPLAY");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(nlohmann::json::parse(r.out).at("guarantee").at("verified").get<bool>()) << r.out;
    std::ofstream(moved / "prior" / "prior.pt", std::ios::app) << "x";
    r = RunPacstudio("verify '" + (moved / "post").string() + "'", "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("the prior's hash differs: " + (moved / "prior" / "prior.pt").string()), std::string::npos) << r.err;
    std::filesystem::rename(dir / "prior.away", dir / "prior");
  }
  Edit(post / "certificate.json", [](nlohmann::json& j) { j["attempts"][0]["result"]["failure"]["c_bound"] = 0.0; });
  r = RunPacstudio("verify '" + post.string() + "' --json", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("does not recompute"), std::string::npos) << r.out;
  EXPECT_EQ(RunPacstudio("verify '" + (dir / "nowhere").string() + "'", "env -u DISPLAY").exit_code, 1);
}

TEST(PosteriorTest, DemonstrationsFromTheTrainingOrTestStreamAreRefused) {
  const auto dir = PriorIn("posterior_streams");
  const std::string prior = (dir / "prior").string();
  const auto post = dir / "post";
  ASSERT_NO_FATAL_FAILURE(FineTune(prior, post, 2, 1));
  // Recording there is refused before a demo is made.
  auto r = RunPacstudio("collect --task push-easy --expert --envs 0:1 --seed 1 --out '" + (dir / "train.hdf5").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("on the training stream (stream 1)"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "train.hdf5"));
  r = RunPacstudio("collect --task push-easy --expert --envs 0:1 --seed 2 --out '" + (dir / "test.hdf5").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("on the test stream (stream 2)"), std::string::npos) << r.err;
  // A prior whose demos came from the test stream (its prior.json says so): every verb that takes it refuses it, naming the stream.
  Edit(dir / "prior" / "prior.json", [](nlohmann::json& j) { j["dataset"]["env_seeds"] = {0, 2}; });
  for (const std::string& verb :
       {"train-posterior --checkpoint '" + prior + "' --n-envs 2 --epochs 1 --out '" + (dir / "other").string() + "'",
        "bound --posterior '" + post.string() + "' --samples 1", "eval --posterior '" + post.string() + "' --envs 0:1",
        "hard-envs --posterior '" + post.string() + "' --envs 0:1 --samples 1",
        "rollout --task push-easy --policy prior --checkpoint '" + prior + "' --envs 0:1"}) {
    SCOPED_TRACE(verb);
    r = RunPacstudio(verb, "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 1);  // an input file refused
    EXPECT_NE(r.err.find("demonstrations from the test stream (stream 2"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("demos.hdf5"), std::string::npos) << r.err;
  }
  Edit(dir / "prior" / "prior.json", [](nlohmann::json& j) { j["dataset"]["env_seeds"] = {1}; });
  r = RunPacstudio("eval --posterior '" + post.string() + "' --envs 0:1", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1);  // an input file refused
  EXPECT_NE(r.err.find("from the training stream (stream 1"), std::string::npos) << r.err;
}

// The Python block of docs/PACBAYES.md that loads an exported policy, as a file.
std::filesystem::path DocsPythonCheck(const std::filesystem::path& dir) {
  std::ifstream in(std::filesystem::path(PACSTUDIO_TEST_ASSET_DIR).parent_path() / "docs" / "PACBAYES.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string open = "```python\n# check_policy.py";
  const auto begin = md.find(open);
  EXPECT_NE(begin, std::string::npos) << "docs/PACBAYES.md has no check_policy.py block";
  const auto end = md.find("```", begin + open.size());
  const auto py = dir / "check_policy.py";
  std::ofstream(py) << md.substr(begin + 10, end - begin - 10);
  return py;
}

TEST(PosteriorTest, ExportedPolicyReproducesPacstudiosActionInPython) {
  const auto dir = test::OutputDir("posterior_export");
  const auto py = DocsPythonCheck(dir);
  for (const std::string task : {"push-easy", "grasp", "nav"}) {
    SCOPED_TRACE(task);
    std::string error;
    const auto prior = test::TrainSmallPrior(dir / task, task, 2, &error);
    ASSERT_FALSE(prior.empty()) << error;
    const auto post = dir / task / "post", out = dir / task / "exported";
    ASSERT_NO_FATAL_FAILURE(FineTune(prior.string(), post, 2, 1));
    // No certificate yet: the policy does not travel without its guarantee.
    auto r = RunPacstudio("export --posterior '" + post.string() + "' --out '" + out.string() + "'", "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("no certificate"), std::string::npos) << r.err;
    ASSERT_EQ(RunPacstudio("bound --posterior '" + post.string() + "' --samples 1", "env -u DISPLAY").exit_code, 0);
    r = RunPacstudio("export --posterior '" + post.string() + "' --out '" + out.string() + "'", "env -u DISPLAY");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"policy.pt", "posterior.json", "certificate.json", "example.json"}) EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
    EXPECT_EQ(ReadJson(out / "certificate.json"), ReadJson(post / "certificate.json"));
    // The docs' Python, on Debian's torch: the same action to 1e-5.
    const std::string log = (dir / (task + "_python.log")).string();
    const int rc = std::system(("/usr/bin/python3 '" + py.string() + "' '" + out.string() + "' > '" + log + "' 2>&1").c_str());
    std::ifstream in(log);
    const std::string printed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(rc, 0) << printed;
    EXPECT_EQ(printed.rfind(task + " [", 0), 0u) << printed;
  }
}

// The shifted regime's path: a prior of push-easy demonstrations fine-tuned,
// bounded and tested on push-hard's environments, which every file names.
TEST(PosteriorTest, APriorOfOneTaskIsFineTunedBoundedAndTestedOnAnother) {
  const auto dir = PriorIn("posterior_shifted");
  const std::string prior = (dir / "prior").string();
  const auto d = dir / "hard";
  auto r = RunPacstudio("train-posterior --task push-hard --checkpoint '" + prior + "' --n-envs 2 --epochs 1 --json --out '" + d.string() + "'",
                        "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("task"), "push-hard");
  EXPECT_NE(r.err.find("push-hard (a prior of push-easy demonstrations)"), std::string::npos) << r.err;
  const auto meta = ReadJson(d / "posterior.json").at("metadata");
  EXPECT_EQ(meta.at("task"), "push-hard");
  EXPECT_EQ(meta.at("prior_task"), "push-easy");
  ASSERT_EQ(RunPacstudio("bound --posterior '" + d.string() + "' --samples 1", "env -u DISPLAY").exit_code, 0);
  EXPECT_EQ(ReadJson(d / "certificate.json").at("task"), "push-hard");
  // The planner takes push's two statements from the certificate, and refuses a lone cost for them.
  r = RunPacstudio("plan --target-success 0.01 --posterior '" + d.string() + "' --json", "env -u DISPLAY");
  ASSERT_LE(r.exit_code, 1) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  EXPECT_FALSE(plan.at("inputs").at("costs_binary").get<bool>());
  EXPECT_EQ(plan.at("task"), "push-hard");
  r = RunPacstudio("plan --target-success 0.5 --posterior '" + d.string() + "' --emp-cost 0.1", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a push-hard cost is not its failure indicator: give --emp-failure"), std::string::npos) << r.err;
  r = RunPacstudio("eval --posterior '" + d.string() + "' --task push-hard --envs 0:2 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev.at("task"), "push-hard");
  EXPECT_TRUE(ev.at("guarantee").at("verified").get<bool>()) << ev.at("guarantee").dump();
  // eval's prior episodes are push-hard's: the rollout verb's there (the same
  // z per test environment), and not push-easy's.
  const auto costs = [&](const std::string& task) {
    const auto o = RunPacstudio("rollout --task " + task + " --policy prior --checkpoint '" + prior + "' --seed 2 --envs 0:2 --json", "env -u DISPLAY");
    EXPECT_EQ(o.exit_code, 0) << o.err;
    const auto j = nlohmann::json::parse(o.out);  // kept: a range-for over parse(...).at(...) would read a destroyed temporary
    std::vector<double> c;
    for (const auto& e : j.at("per_episode")) c.push_back(e.at("cost").get<double>());
    return c;
  };
  const auto evaluated = ev.at("episodes").at("prior_cost").get<std::vector<double>>();
  EXPECT_EQ(costs("push-hard"), evaluated);
  EXPECT_NE(costs("push-easy"), evaluated);
  // A task whose observations or actions are not the prior's is refused, naming both.
  r = RunPacstudio("train-posterior --task nav --checkpoint '" + prior + "' --n-envs 2 --out '" + (dir / "nav").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a push-easy prior cannot run on nav"), std::string::npos) << r.err;
}

TEST(PosteriorTest, BadInputsAreNamed) {
  const auto dir = PriorIn("posterior_bad");
  const std::string prior = (dir / "prior").string();
  const auto d = dir / "bad";
  auto r = RunPacstudio("train-posterior --task grasp --checkpoint '" + prior + "' --n-envs 4 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a push-easy prior cannot run on grasp"), std::string::npos) << r.err;
  r = RunPacstudio("train-posterior --checkpoint '" + prior + "' --n-envs 0 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("N = 0"), std::string::npos) << r.err;
  r = RunPacstudio("train-posterior --checkpoint '" + (dir / "no-prior").string() + "' --n-envs 4 --out '" + d.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1);  // an input file refused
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
  // Metadata edited by hand into the wrong kind is refused naming the file, for every kind a
  // reader could meet, and the restored file loads again.
  const auto saved = ReadJson(d / "posterior.json");
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"prior_hash", true}, {"prior_hash", nullptr}, {"task", 3}, {"prior", nlohmann::json::array()}}) {
    Edit(d / "posterior.json", [&](nlohmann::json& j) { j["metadata"][key] = value; });
    r = RunPacstudio("eval --posterior '" + d.string() + "' --envs 0:1", "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, 1) << key << " = " << value.dump();
    EXPECT_NE(r.err.find((d / "posterior.json").string() + ": its metadata must name"), std::string::npos) << r.err;
    std::ofstream(d / "posterior.json") << saved.dump(1);
  }
  Edit(d / "posterior.json", [](nlohmann::json& j) { j["metadata"].erase("prior_hash"); });
  r = RunPacstudio("export --posterior '" + d.string() + "' --out '" + (dir / "bad.pt").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("its metadata must name"), std::string::npos) << r.err;
  std::ofstream(d / "posterior.json") << saved.dump(1);
  EXPECT_EQ(RunPacstudio("eval --posterior '" + d.string() + "' --envs 0:1", "env -u DISPLAY").exit_code, 0);
}

}  // namespace
}  // namespace pac
