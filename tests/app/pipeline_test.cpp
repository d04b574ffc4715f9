// The headless pipeline as a user runs it: the real binary, the smoke preset
// on all three tasks under EGL with no display, then the files it leaves
// (results, the paper's table, figures, index.html) read back and checked;
// and a run killed in every stage that resumes to the same numbers.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <regex>
#include <functional>
#include <thread>

#include "tests/support/kill.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

using test::ReadJson;

// Pixels of a colour within a tolerance.
int CountColour(const cv::Mat& bgr, int r, int g, int b, int tol) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const auto p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - r) <= tol && std::abs(p[1] - g) <= tol && std::abs(p[0] - b) <= tol ? 1 : 0;
    }
  }
  return n;
}

// The smoke preset's tolerance for "the posterior no worse than the prior":
// 48 test environments, 5 NES epochs on N = 32 from a prior of a few demos.
constexpr double kPosteriorTolerance = 0.15;

TEST(PipelineTest, SmokeRunOfAllTasksWritesAWellFormedReportWithValidBounds) {
  const auto out = test::OutputDir("pipeline_all");
  // The report as it first appears: written when grasp finishes, while
  // push-easy and nav still run (index.html comes last of its three files,
  // and the next report is a whole task later).
  std::atomic<bool> stop{false};
  std::string first_html, first_json;
  std::thread watcher([&] {
    for (; !stop; std::this_thread::sleep_for(std::chrono::milliseconds(20))) {
      if (!std::filesystem::exists(out / "index.html")) continue;
      first_html = test::SlurpFile(out / "index.html");
      first_json = test::SlurpFile(out / "results.json");
      return;
    }
  });
  const auto r = test::RunPacstudio("pipeline --task all --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  stop = true;
  watcher.join();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    SCOPED_TRACE("the report written after grasp");
    EXPECT_NE(r.err.find("pipeline: report of grasp (push-easy, nav still to come)"), std::string::npos) << r.err;
    ASSERT_FALSE(first_json.empty());
    const auto first = nlohmann::json::parse(first_json);
    ASSERT_EQ(first["tasks"].size(), 1u);
    EXPECT_EQ(first["tasks"][0]["task"], "grasp");
    EXPECT_EQ(first["pending"], (nlohmann::json{"push-easy", "nav"}));
    EXPECT_NE(first_html.find("Not finished yet: push-easy, nav."), std::string::npos) << first_html;
    EXPECT_NE(first_html.find("src=\"figures/grasp_posterior.png\""), std::string::npos);
  }
  const nlohmann::json results = ReadJson(out / "results.json");
  EXPECT_EQ(results["format"], "pacstudio-results-1");
  EXPECT_EQ(results["preset"], "smoke");
  ASSERT_EQ(results["tasks"].size(), 3u);
  const std::string md = test::SlurpFile(out / "results.md"), html = test::SlurpFile(out / "index.html");
  EXPECT_NE(md.find("| task | N | guaranteed success | cost bound | prior success | posterior success | prior mean cost | posterior mean cost | test environments |"),
            std::string::npos)
      << md;
  EXPECT_EQ(results["pending"], nlohmann::json::array());
  EXPECT_EQ(html.find("Not finished yet"), std::string::npos);
  std::vector<std::string> names;
  for (const auto& t : results["tasks"]) {
    const std::string task = t["task"].get<std::string>();
    names.push_back(task);
    SCOPED_TRACE(task);
    EXPECT_EQ(t["n_envs"].get<long long>(), 32);
    for (const char* key : {"prior_success", "posterior_success", "guaranteed_success", "cost_bound", "prior_mean_cost", "posterior_mean_cost", "kl"}) {
      const double v = t[key].get<double>();
      EXPECT_TRUE(std::isfinite(v)) << key;
      EXPECT_GE(v, 0.0) << key;
      if (std::string(key) != "kl") {
        EXPECT_LE(v, 1.0) << key;
      }
    }
    // The certificate verifies, and its chains hold: C_hat <= C_bar <= C_bound <= 1 for the failure
    // indicator and for the cost, by the independent estimator, with the paper's deltas split
    // between the two statements where they differ (push).
    ASSERT_TRUE(t["certificate_verified"].get<bool>()) << t.dump();
    const auto& cert = t["certificate"];
    ASSERT_EQ(cert["attempts"].size(), 1u);
    const auto& b = cert["attempts"][0]["result"];
    EXPECT_EQ(t["estimator"], "independent");
    EXPECT_EQ(b["bound_samples"].get<long long>(), 32 * 4);
    EXPECT_DOUBLE_EQ(b["delta"].get<double>(), 0.009);
    EXPECT_DOUBLE_EQ(b["delta_prime"].get<double>(), 0.001);
    EXPECT_DOUBLE_EQ(b["probability_both"].get<double>(), 0.99);
    const bool binary = task != "push-easy";
    EXPECT_EQ(b["costs_binary"].get<bool>(), binary);
    EXPECT_DOUBLE_EQ(b["split"]["delta_each"].get<double>(), binary ? 0.009 : 0.0045);
    EXPECT_DOUBLE_EQ(b["split"]["delta_prime_each"].get<double>(), binary ? 0.001 : 0.0005);
    for (const char* which : {"failure", "cost"}) {
      SCOPED_TRACE(which);
      const auto& w = b[which];
      EXPECT_LE(b[std::string(which) == "failure" ? "emp_failure" : "emp_cost"].get<double>(), w["c_bar"].get<double>());
      EXPECT_LE(w["c_bar"].get<double>(), w["c_bound"].get<double>());
      EXPECT_LE(w["c_bound"].get<double>(), 1.0);
    }
    if (binary) {
      EXPECT_EQ(b["failure"], b["cost"]);
    }
    EXPECT_LE(b["emp_cost"].get<double>(), b["emp_failure"].get<double>() + 1e-12) << "a cost is at most 1, and 0 on success";
    EXPECT_NEAR(t["guaranteed_success"].get<double>(), 1.0 - b["failure"]["c_bound"].get<double>(), 1e-12);
    EXPECT_NEAR(t["cost_bound"].get<double>(), b["cost"]["c_bound"].get<double>(), 1e-12);
    EXPECT_NEAR(b["kl"].get<double>(), t["kl"].get<double>(), 1e-9);
    EXPECT_EQ(t["test_size"].get<long long>(), 48);
    EXPECT_TRUE(t["guarantee_holds"].get<bool>()) << "1 - C_bound " << t["guaranteed_success"] << " > posterior " << t["posterior_success"];
    EXPECT_GE(t["posterior_success"].get<double>(), t["prior_success"].get<double>() - kPosteriorTolerance);
    EXPECT_EQ(t["test_stream"].get<int>(), 2);
    EXPECT_EQ(t["train_stream"].get<int>(), 1);
    // The paired comparison: its counts are the test successes, and eval's per-environment lists give the same counts.
    const auto& q = t["paired"];
    const long long n = q["n"].get<long long>();
    EXPECT_EQ(n, 48);
    EXPECT_EQ(q["both"].get<long long>() + q["prior_only"].get<long long>() + q["posterior_only"].get<long long>() + q["neither"].get<long long>(), n);
    EXPECT_NEAR(t["prior_success"].get<double>(), static_cast<double>(q["both"].get<long long>() + q["prior_only"].get<long long>()) / n, 1e-12);
    EXPECT_NEAR(t["posterior_success"].get<double>(), static_cast<double>(q["both"].get<long long>() + q["posterior_only"].get<long long>()) / n, 1e-12);
    EXPECT_GT(q["mcnemar_p"].get<double>(), 0.0);
    EXPECT_LE(q["mcnemar_p"].get<double>(), 1.0);
    {
      const auto eval = nlohmann::json::parse(std::ifstream(out / task / "posterior" / "results.json"));
      const auto& e = eval["episodes"];
      ASSERT_EQ(e["env"].size(), static_cast<std::size_t>(n));
      long long prior_only = 0, posterior_only = 0;
      for (std::size_t i = 0; i < e["env"].size(); ++i) {
        EXPECT_EQ(e["env"][i].get<long long>(), static_cast<long long>(i));
        const bool a = e["prior_success"][i].get<bool>(), p = e["posterior_success"][i].get<bool>();
        for (const char* key : {"prior_cost", "posterior_cost"}) {
          const double c = e[key][i].get<double>();
          EXPECT_TRUE(c >= 0.0 && c <= 1.0) << key << " " << c;
        }
        if (task == "grasp") {
          EXPECT_EQ(e["prior_cost"][i].get<double>(), a ? 0.0 : 1.0) << "grasp's cost is 0 on success, else 1";
        }
        prior_only += a && !p;
        posterior_only += p && !a;
      }
      EXPECT_EQ(prior_only, q["prior_only"].get<long long>());
      EXPECT_EQ(posterior_only, q["posterior_only"].get<long long>());
    }
    EXPECT_NE(md.find("Paired on the same 48 test environments"), std::string::npos) << md;
    // A table row per task.
    EXPECT_TRUE(std::regex_search(md, std::regex("\\| " + task + " \\| 32 \\| ([01]\\.[0-9]{3} \\| ){6}48 \\|"))) << md;
    // Every stage left its marker.
    for (const char* stage : {"demos", "prior", "posterior", "bound", "eval"}) {
      EXPECT_TRUE(std::filesystem::exists(out / task / (std::string(stage) + ".done"))) << stage;
    }
    // Figures: in the page, readable PNGs of the stated size, with something drawn in them.
    ASSERT_EQ(t["figures"].size(), 3u);
    for (const auto& f : t["figures"]) {
      const std::string file = f["file"].get<std::string>();
      SCOPED_TRACE(file);
      EXPECT_NE(html.find("src=\"" + file + "\""), std::string::npos);
      const cv::Mat img = cv::imread((out / file).string(), cv::IMREAD_COLOR);
      ASSERT_FALSE(img.empty());
      if (file.find("_samples_") != std::string::npos) {
        EXPECT_EQ(img.cols, 720);
        EXPECT_EQ(img.rows, 540);
        // The 2K policies in green (success) or red (failure).
        EXPECT_GT(CountColour(img, 60, 220, 90, 12) + CountColour(img, 235, 60, 50, 12), 30);
        EXPECT_LE(f["prior_successes"].get<int>(), 4);
        // The figure's environment is the hardest for the prior of the scanned
        // ones, and the figure's own rollouts count what the scan counted.
        const auto& hard = t["hard_envs"];
        EXPECT_EQ(hard["test_envs"], (nlohmann::json{0, 8}));
        ASSERT_EQ(hard["envs"].size(), 8u);
        int fewest = 5;
        for (const auto& h : hard["envs"]) fewest = std::min(fewest, h["prior_successes"].get<int>());
        EXPECT_EQ(hard["envs"][0]["env"], f["env"]);
        EXPECT_EQ(hard["envs"][0]["prior_successes"].get<int>(), fewest);
        EXPECT_EQ(hard["envs"][0]["prior_successes"], f["prior_successes"]);
        EXPECT_EQ(hard["envs"][0]["posterior_successes"], f["posterior_successes"]);
        EXPECT_NE(file.find("_samples_env" + std::to_string(f["env"].get<long long>()) + ".png"), std::string::npos);
      } else {
        EXPECT_EQ(img.cols, 1240);
        EXPECT_EQ(img.rows, 400);
        EXPECT_GT(CountColour(img, 66, 135, 245, 10) + CountColour(img, 160, 90, 220, 10), 100) << "no curve drawn";
        EXPECT_GT(CountColour(img, 60, 60, 60, 5), 300) << "no axes drawn";
      }
    }
  }
  EXPECT_EQ(names, (std::vector<std::string>{"grasp", "push-easy", "nav"}));
  // The reports after push-easy and after nav reused grasp's samples figures; nav's were rolled out once.
  EXPECT_NE(r.err.find("report: grasp: the samples figures of"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("report: nav: the samples figures of"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("report: "), std::string::npos) << r.out;
  // Demos of an older expert are told apart: nav's marker names its expert's version (2); grasp's, unchanged since, names none.
  EXPECT_FALSE(ReadJson(out / "grasp" / "demos.done")["settings"]["demos"].contains("expert_version"));
  EXPECT_EQ(ReadJson(out / "nav" / "demos.done")["settings"]["demos"]["expert_version"], 2);
  // Tasks named in a list: each found done, and the report is of those tasks, in the order named.
  // The report rolls out a task's samples figures once and reuses them while
  // its posterior, prior and sizes stay (grasp's here), not where a figure is gone (nav's).
  const std::string nav_samples = test::TaskResults(results, "nav")["figures"][2]["file"].get<std::string>();
  ASSERT_NE(nav_samples.find("_samples_env"), std::string::npos) << nav_samples;
  std::filesystem::remove(out / nav_samples);
  const auto listed = test::RunPacstudio("pipeline --task nav,grasp --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  for (const char* task : {"nav", "grasp"}) {
    EXPECT_NE(listed.err.find(std::string("pipeline ") + task + ": stage 5/5 eval: done"), std::string::npos) << listed.err;
  }
  EXPECT_NE(listed.err.find("report: grasp: the samples figures of " + (out / "grasp" / "posterior" / "report-samples.json").string()), std::string::npos)
      << listed.err;
  EXPECT_EQ(listed.err.find("report: nav: the samples figures of"), std::string::npos) << listed.err;
  EXPECT_TRUE(std::filesystem::exists(out / nav_samples));
  EXPECT_EQ(listed.err.find("pipeline push-easy"), std::string::npos) << listed.err;
  const nlohmann::json two = ReadJson(out / "results.json");
  ASSERT_EQ(two["tasks"].size(), 2u);
  EXPECT_EQ(two["tasks"][0]["task"], "nav");
  EXPECT_EQ(two["tasks"][1]["task"], "grasp");
  EXPECT_EQ(two["pending"], nlohmann::json::array());
  for (const char* task : {"nav", "grasp"}) {
    EXPECT_EQ(test::TaskResults(two, task)["hard_envs"], test::TaskResults(results, task)["hard_envs"]) << task;
    EXPECT_EQ(test::TaskResults(two, task)["figures"], test::TaskResults(results, task)["figures"]) << task;
  }
  // A folder from before nav's expert changed (its marker without the
  // version): the demos and all after them are redone, the old kept aside.
  // On a copy of nav's folder (the tests that share this run read it whole),
  // killed at the prior's first checkpoint, once the demos are redone.
  const auto old = test::OutputDir("pipeline_old_nav");
  std::filesystem::copy(out / "nav", old / "nav", std::filesystem::copy_options::recursive);
  nlohmann::json nav_marker = ReadJson(old / "nav" / "demos.done");
  nav_marker["settings"]["demos"].erase("expert_version");
  std::ofstream(old / "nav" / "demos.done") << nav_marker.dump();
  const auto old_log = old / "pipeline.log";
  ASSERT_TRUE(test::KilledAt({"--gfx", "egl", "pipeline", "--task", "nav", "--preset", "smoke", "--out", old.string()}, old_log, "nav/prior/prior\\.json$"))
      << test::SlurpFile(old_log);
  const std::string again = test::SlurpFile(old_log);
  EXPECT_EQ(again.find("stage 1/5 demos: done"), std::string::npos) << again;
  EXPECT_NE(again.find("stage 1/5 demos"), std::string::npos) << again;
  EXPECT_TRUE(std::filesystem::exists(old / "nav" / "demos.hdf5.old"));
  EXPECT_TRUE(std::filesystem::exists(old / "nav" / "prior.old"));
  EXPECT_EQ(ReadJson(old / "nav" / "demos.done")["settings"]["demos"]["expert_version"], 2);
}

// Whether a bound's progress file (bound-independent-M-seed-S.json) is in `dir`.
bool BoundProgressFile(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().filename().string().rfind("bound-independent-4-seed-", 0) == 0) return true;
  }
  return false;
}

// The kill matrix of one task's pipeline: a kill -9 mid-collection, then one
// at the worst moment of each stage's commits (between the files of a prior
// checkpoint and between their renames, before a stage's marker, between
// NES epochs, between bound chunks, between the certificate and the bound's
// progress, between eval's two files, between two figures of the report).
// After each, what was complete is still there and opens; the last run
// resumes to the uninterrupted run's numbers, to the bit.
TEST(PipelineTest, RunKilledInEveryStageResumesToTheUninterruptedNumbers) {
  // The uninterrupted run: grasp's of the smoke run.
  std::string why;
  const auto whole = test::SmokeRunFolder(&why);
  ASSERT_FALSE(whole.empty()) << why;
  const auto base = test::OutputDir("pipeline_kill");
  const auto killed = base / "killed";
  const auto log = base / "killed.log";
  const std::vector<std::string> args{"--gfx", "egl", "pipeline", "--task", "grasp", "--preset", "smoke", "--out", killed.string()};
  const auto g = killed / "grasp";
  const auto prior = g / "prior", post = g / "posterior";
  const auto log_text = [&] { return test::SlurpFile(log); };

  // Mid-collection, whatever is in flight (the dataset's own kill test covers more).
  test::KillWhen(args, log, [&] { return std::filesystem::exists(g / "demos.hdf5"); });
  // (On a fast machine the collection may have finished before the kill landed: the run counts below allow for it.)
  const bool demos_finished_first = std::filesystem::exists(g / "demos.done");
  const bool prior_started_first = std::filesystem::exists(g / "prior.time");

  // The prior: epoch 3's weights written, its optimizer's not yet renamed. Epochs 1 and 2 stand.
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/prior/optimizer\\.pt\\.next$#3")) << log_text();
  EXPECT_EQ(ReadJson(prior / "prior.json")["epochs_done"], 2);
  // Resumed at epoch 2; epoch 4's commit cut between its renames (prior.pt and
  // optimizer.pt in place, prior.json still epoch 3's): the next run finishes it.
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/prior/prior\\.json$#2")) << log_text();
  EXPECT_EQ(ReadJson(prior / "prior.json")["epochs_done"], 3);
  EXPECT_TRUE(std::filesystem::exists(prior / "prior.json.next"));
  // The prior trained to the end, killed before the stage's marker.
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/prior\\.done$")) << log_text();
  EXPECT_NE(log_text().find("its commit is finished now"), std::string::npos) << log_text();
  EXPECT_FALSE(std::filesystem::exists(g / "prior.done"));

  // Fine-tuning: killed as its third epoch's posterior.json was to replace the second's.
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/posterior/posterior\\.json$#3")) << log_text();
  const auto nes = ReadJson(post / "posterior.json");
  EXPECT_GT(nes["history"].size(), 0u);
  EXPECT_LT(nes["history"].size(), 5u) << "the smoke preset's 5 epochs were all done before the kill";

  // The bound: one chunk saved, the next cut; then the certificate written, its progress not.
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/posterior/bound-independent-4-seed-[0-9]+\\.json$#2")) << log_text();
  ASSERT_TRUE(BoundProgressFile(post));
  for (const auto& e : std::filesystem::directory_iterator(post)) {
    if (e.path().filename().string().rfind("bound-independent-4-seed-", 0) != 0 || e.path().extension() != ".json") continue;
    const auto progress = ReadJson(e.path());
    EXPECT_GT(progress["rollouts_done"].get<long long>(), 0);
    EXPECT_LT(progress["rollouts_done"].get<long long>(), progress["rollouts"].get<long long>());
  }
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/posterior/certificate\\.json$")) << log_text();
  EXPECT_FALSE(std::filesystem::exists(post / "certificate.json"));

  // The evaluation: results.json written, results.md not (the stage is redone).
  ASSERT_TRUE(test::KilledAt(args, log, "grasp/posterior/results\\.md$")) << log_text();
  EXPECT_TRUE(std::filesystem::exists(post / "results.json"));
  EXPECT_FALSE(std::filesystem::exists(g / "eval.done"));

  // The report: the prior's figure drawn, the posterior's cut before its rename.
  ASSERT_TRUE(test::KilledAt(args, log, "figures/grasp_posterior\\.png$")) << log_text();
  EXPECT_FALSE(cv::imread((killed / "figures" / "grasp_prior.png").string()).empty());
  EXPECT_FALSE(std::filesystem::exists(killed / "figures" / "grasp_posterior.png"));

  // Every file a kill left opens cleanly.
  auto r = test::RunPacstudio("dataset validate '" + (g / "demos.hdf5").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;

  r = test::RunPacstudio("pipeline --task grasp --preset smoke --out '" + killed.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err << "\n" << log_text();
  const auto a = test::TaskResults(ReadJson(whole / "results.json"), "grasp"), b = ReadJson(killed / "results.json")["tasks"][0];
  ASSERT_FALSE(a.is_null()) << "the smoke run's results.json has no grasp";
  for (const char* key : {"prior_success", "posterior_success", "guaranteed_success", "cost_bound", "kl", "best_epoch", "posterior_hash"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  // The certificate's counts and bounds (not its dates).
  ASSERT_EQ(b["certificate"]["attempts"].size(), 1u);
  for (const char* key : {"seed", "rollouts", "failures", "cost_sum", "result"}) {
    EXPECT_EQ(a["certificate"]["attempts"][0][key], b["certificate"]["attempts"][0][key]) << key;
  }
  // The same prior and posterior, to the bit.
  // (The weights' file; optimizer.pt's bytes name each parameter by its
  // address in memory, as libtorch 1.13 saves an optimizer, so they differ
  // between two uninterrupted runs too.)
  EXPECT_EQ(ReadJson(whole / "grasp" / "prior" / "prior.json")["weights"]["prior.pt"], ReadJson(prior / "prior.json")["weights"]["prior.pt"]);
  EXPECT_EQ(ReadJson(whole / "grasp" / "posterior" / "posterior.json")["best"], ReadJson(post / "posterior.json")["best"]);
  EXPECT_FALSE(cv::imread((killed / "figures" / "grasp_posterior.png").string()).empty());
  for (const auto& e : std::filesystem::recursive_directory_iterator(killed)) {
    const auto name = e.path().filename().string();
    EXPECT_TRUE(name.find(".tmp") == std::string::npos && name.find(".next") == std::string::npos) << "left behind: " << e.path();
  }
  // Each marker counts the runs its stage took, the killed ones too, and
  // their seconds; the uninterrupted run took one of each.
  const std::pair<const char*, int> runs[] = {
      {"demos", demos_finished_first ? 1 : 2}, {"prior", prior_started_first ? 5 : 4}, {"posterior", 2}, {"bound", 3}, {"eval", 2}};
  for (const auto& [stage, n] : runs) {
    SCOPED_TRACE(stage);
    const auto m = ReadJson(g / (std::string(stage) + ".done")), w = ReadJson(whole / "grasp" / (std::string(stage) + ".done"));
    EXPECT_EQ(m["runs"], n);
    EXPECT_GE(m["seconds"].get<double>(), m["seconds_last_run"].get<double>());
    EXPECT_EQ(w["runs"], 1);
    EXPECT_EQ(w["seconds"], w["seconds_last_run"]);
    EXPECT_FALSE(std::filesystem::exists(g / (std::string(stage) + ".time"))) << "the stage is done; its clock's file goes";
  }
}

TEST(PipelineTest, RedoesAStageWhoseOutputWasDeletedAndTheStagesAfterIt) {
  // push-easy's folder of the smoke run, copied: nothing to do there.
  std::string why;
  const auto smoke = test::SmokeRunFolder(&why);
  ASSERT_FALSE(smoke.empty()) << why;
  const auto out = test::OutputDir("pipeline_redo");
  std::filesystem::copy(smoke / "push-easy", out / "push-easy", std::filesystem::copy_options::recursive);
  auto r = test::RunPacstudio("pipeline --task push-easy --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto before = ReadJson(out / "results.json")["tasks"][0];
  const char* stages[] = {"demos", "prior", "posterior", "bound", "eval"};
  for (int i = 0; i < 5; ++i) {
    const std::string line = "stage " + std::to_string(i + 1) + "/5 " + stages[i] + ": done";
    EXPECT_NE(r.err.find(line), std::string::npos) << line << "\n" << r.err;
  }
  // Delete the bound's output: the bound and the evaluation run again; the prior and posterior do not.
  std::filesystem::remove(out / "push-easy" / "posterior" / "certificate.json");
  r = test::RunPacstudio("pipeline --task push-easy --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("stage 3/5 posterior: done"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stage 4/5 bound: done"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "push-easy" / "posterior" / "results.json.old"));
  const auto after = ReadJson(out / "results.json")["tasks"][0];
  EXPECT_EQ(before["certificate"]["attempts"][0]["result"], after["certificate"]["attempts"][0]["result"]);
  EXPECT_EQ(before["guaranteed_success"], after["guaranteed_success"]);
  EXPECT_EQ(before["posterior_success"], after["posterior_success"]);
  // A certificate edited to promise more than its counts give: the report shows no guarantee, and says why.
  const auto cert_file = out / "push-easy" / "posterior" / "certificate.json";
  nlohmann::json cert = ReadJson(cert_file);
  cert["attempts"][0]["result"]["failure"]["c_bound"] = 0.0;
  std::ofstream(cert_file) << cert.dump();
  r = test::RunPacstudio("pipeline --task push-easy --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto edited = ReadJson(out / "results.json")["tasks"][0];
  EXPECT_FALSE(edited["certificate_verified"].get<bool>());
  EXPECT_FALSE(edited.contains("guaranteed_success"));
  EXPECT_NE(edited["certificate_problems"].dump().find("does not recompute"), std::string::npos) << edited.dump();
  EXPECT_NE(test::SlurpFile(out / "results.md").find("| push-easy | 32 | - | - |"), std::string::npos) << test::SlurpFile(out / "results.md");
  EXPECT_NE(test::SlurpFile(out / "index.html").find("not shown (does not recompute"), std::string::npos);
  // The posterior edited after its evaluation: the report refuses to pass the old numbers off as this posterior's.
  const auto post_file = out / "push-easy" / "posterior" / "posterior.json";
  nlohmann::json post = ReadJson(post_file);
  post["best"]["mu"][0] = post["best"]["mu"][0].get<double>() + 0.5;
  std::ofstream(post_file) << post.dump();
  r = test::RunPacstudio("pipeline --task push-easy --preset smoke --out '" + out.string() + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("evaluated another posterior"), std::string::npos) << r.err;
}

TEST(PipelineTest, BadPresetOrTaskIsAUsageError) {
  const auto out = test::OutputDir("pipeline_bad");
  auto r = test::RunPacstudio("pipeline --task grasp --preset huge --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("huge"), std::string::npos) << r.err;
  r = test::RunPacstudio("pipeline --task juggling --preset smoke --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("juggling"), std::string::npos) << r.err;
  // A list with an unknown or a repeated task: refused before anything runs or is written.
  r = test::RunPacstudio("pipeline --task push-easy,juggling --preset smoke --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("juggling"), std::string::npos) << r.err;
  r = test::RunPacstudio("pipeline --task nav,push-easy,nav --preset smoke --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nav is named twice"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "push-easy"));
  EXPECT_FALSE(std::filesystem::exists(out / "nav"));
}

}  // namespace
}  // namespace pac
