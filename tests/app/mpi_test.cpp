// MPI scale-out as a user runs it: `mpirun -np 2 pacstudio train-posterior
// --mpi` and `bound --posterior --mpi` on one machine, against the same
// commands in one process: the same posterior and the same bound.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "tests/support/test_paths.h"

namespace pac {
namespace {

using test::ReadJson;

std::string Mpirun(const std::string& before = "") {
  // The sanitizer build's ranks keep OpenMPI's plugins loaded to the end
  // (tests/sanitizers/keep_loaded.cpp), so that LeakSanitizer can name them.
  const char* preload = std::getenv("PACSTUDIO_MPI_PRELOAD");
  const std::string keep = preload != nullptr && *preload != '\0' ? "LD_PRELOAD='" + std::string(preload) + "' " : "";
  return "env -u DISPLAY " + keep + before + "mpirun " + (geteuid() == 0 ? "--allow-run-as-root " : "") + "--oversubscribe -np 2";
}

TEST(MpiTest, TwoRanksGiveTheSinglePosteriorAndBound) {
  const auto dir = test::OutputDir("mpi");
  std::string error;
  const auto prior = test::TrainSmallPrior(dir, "grasp", 3, &error);
  ASSERT_FALSE(prior.empty()) << error;
  const std::string mpirun = Mpirun();
  // N = 5: 10 rollouts an epoch, 15 for the bound, split 5/5 and 7/8 over the ranks.
  const std::string train = "train-posterior --checkpoint '" + prior.string() + "' --n-envs 5 --epochs 3 --threads 1 --out ";
  auto r = test::RunPacstudio(train + "'" + (dir / "single").string() + "'", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunPacstudio(train + "'" + (dir / "ranks").string() + "' --mpi", mpirun);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("on each of 2 MPI ranks"), std::string::npos) << r.err;
  const auto a = ReadJson(dir / "single" / "posterior.json"), b = ReadJson(dir / "ranks" / "posterior.json");
  ASSERT_EQ(a["history"].size(), 3u);
  ASSERT_EQ(b["history"].size(), 3u);
  for (std::size_t e = 0; e < 3; ++e) {
    EXPECT_NEAR(a["history"][e]["empirical_cost"].get<double>(), b["history"][e]["empirical_cost"].get<double>(), 1e-12) << e;
  }
  for (const char* key : {"mu", "log_var"}) {
    const auto x = a[key].get<std::vector<double>>(), y = b[key].get<std::vector<double>>();
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], y[i], 1e-6) << key << " " << i;
  }
  // The fine-tuning moved the posterior: the comparison is not of two priors.
  EXPECT_GT(std::abs(a["mu"][0].get<double>()) + std::abs(a["log_var"][0].get<double>()), 1e-6);
  // The same seed for both (the default one comes from the posterior's hash, which a last bit would change).
  r = test::RunPacstudio("bound --posterior '" + (dir / "single").string() + "' --samples 3 --seed 7 --threads 1", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunPacstudio("bound --posterior '" + (dir / "ranks").string() + "' --samples 3 --seed 7 --threads 1 --mpi", mpirun);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto ca = ReadJson(dir / "single" / "certificate.json")["attempts"][0], cb = ReadJson(dir / "ranks" / "certificate.json")["attempts"][0];
  EXPECT_EQ(ca["failures"], cb["failures"]);
  EXPECT_NEAR(ca["cost_sum"].get<double>(), cb["cost_sum"].get<double>(), 1e-9);
  const auto ba = ca["result"], bb = cb["result"];
  for (const char* key : {"emp_cost", "emp_failure", "guaranteed_success", "cost_bound", "kl"}) {
    EXPECT_NEAR(ba[key].get<double>(), bb[key].get<double>(), 1e-6) << key;
  }
}

// `mpirun -np 2 pacstudio pipeline --mpi`, as on a cluster: rank 0 runs the
// serial stages and the report, both ranks the posterior and the bound; the
// numbers equal a single process's, rank 1 prints nothing, and a second run
// finds every stage done and stops both ranks.
TEST(MpiTest, TwoRankPipelineGivesTheSingleProcessResults) {
  // The single process: grasp's run of the smoke preset (ctest's fixture), in one process, its threads as many as the cores.
  std::string why;
  const auto single = test::SmokeRunFolder(&why);
  ASSERT_FALSE(single.empty()) << why;
  const auto dir = test::OutputDir("mpi_pipeline");
  const std::string args = "--gfx egl pipeline --task grasp --preset smoke --threads 1 --out ";
  auto r = test::RunPacstudio(args + "'" + (dir / "ranks").string() + "' --mpi", Mpirun("timeout 600 "));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("stage 3/5 posterior on 2 MPI ranks"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stage 4/5 bound on 2 MPI ranks"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("on each of 2 MPI ranks"), std::string::npos) << r.err;  // train-posterior split its epochs
  for (const char* once : {"pipeline grasp: stage 1/5 demos\n", "pipeline: report\n"}) {
    const auto first = r.err.find(once);
    EXPECT_NE(first, std::string::npos) << once << r.err;
    EXPECT_EQ(r.err.find(once, first + 1), std::string::npos) << "printed by both ranks: " << once;
  }
  const auto a = ReadJson(single / "grasp" / "posterior" / "posterior.json");
  const auto b = ReadJson(dir / "ranks" / "grasp" / "posterior" / "posterior.json");
  for (const char* key : {"mu", "log_var"}) {
    const auto x = a[key].get<std::vector<double>>(), y = b[key].get<std::vector<double>>();
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], y[i], 1e-6) << key << " " << i;
  }
  const auto rb = ReadJson(dir / "ranks" / "results.json");
  ASSERT_EQ(rb["tasks"].size(), 1u);
  const auto ta = test::TaskResults(ReadJson(single / "results.json"), "grasp"), tb = rb["tasks"][0];
  ASSERT_FALSE(ta.is_null()) << "the smoke run's results.json has no grasp";
  for (const char* key : {"guaranteed_success", "prior_success", "posterior_success"}) {
    ASSERT_TRUE(ta.contains(key) && tb.contains(key)) << key << "\n" << ta.dump(1);
    EXPECT_NEAR(ta[key].get<double>(), tb[key].get<double>(), 1e-6) << key;
  }
  // Everything is done: rank 0 skips every stage and still releases rank 1 (timeout would say 124).
  r = test::RunPacstudio(args + "'" + (dir / "ranks").string() + "' --mpi", Mpirun("timeout 300 "));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("stage 4/5 bound: done"), std::string::npos) << r.err;
}

// An error on one rank alone ends the whole job, named, instead of leaving the
// other ranks waiting for it in the next gather: here rank 0, the one that
// writes, cannot create --out after the first epoch.
TEST(MpiTest, AnErrorOnOneRankEndsEveryRank) {
  const auto dir = test::OutputDir("mpi_error");
  std::string error;
  const auto prior = test::TrainSmallPrior(dir, "grasp", 3, &error);
  ASSERT_FALSE(prior.empty()) << error;
  std::ofstream(dir / "a_file") << "not a folder\n";
  const auto r = test::RunPacstudio("train-posterior --checkpoint '" + prior.string() + "' --n-envs 2 --epochs 3 --threads 1 --mpi --out '" +
                                        (dir / "a_file" / "out").string() + "'",
                                    Mpirun("timeout 300 "));
  EXPECT_NE(r.exit_code, 124) << "the ranks were still waiting when timeout stopped them";
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("pacstudio: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a_file/out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pac
