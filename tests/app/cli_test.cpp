// The command line as a user meets it: the real binary, real files.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "core/scene/mesh_io.h"
#include "core/tasks/mug.h"
#include "core/util/progress_line.h"
#include "core/util/version.h"
#include "datasets/image_io.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

using test::RunPacstudio;

// One line "pacstudio: error: ..." then the usage.
void ExpectUsageError(const test::CommandResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string first = r.err.substr(0, r.err.find('\n'));
  EXPECT_EQ(first.rfind("pacstudio: error: ", 0), 0u) << r.err;
  EXPECT_NE(first.find(needle), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("usage: pacstudio"), std::string::npos) << r.err;
}

TEST(CliTest, UnknownVerbSceneOrOptionIsAUsageError) {
  ExpectUsageError(RunPacstudio("frobnicate"), "unknown verb 'frobnicate'");
  ExpectUsageError(RunPacstudio("render --scene kitchen --out /tmp/x"), "unknown scene 'kitchen'");
  ExpectUsageError(RunPacstudio("render --out /tmp/x --bogus 3"), "--bogus");
  ExpectUsageError(RunPacstudio("render --steps -4 --out /tmp/x"), "--steps");
  ExpectUsageError(RunPacstudio("--gfx vulkan render --out /tmp/x"), "--gfx");
  ExpectUsageError(RunPacstudio("bench sideways"), "unknown benchmark 'sideways'");
}

// A preset is a file, read whole before any stage runs: a typo in a key (it
// would silently keep a default), a number out of range or a missing task is
// refused with the file and the key named, and nothing is written.
// One version, from one place: what --version prints is what datasets and certificates record.
TEST(CliTest, VersionPrintsTheOneVersion) {
  const auto r = RunPacstudio("--version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("pacstudio ") + SoftwareVersion() + "\n");
}

// --log-level: quiet leaves the result on stdout and nothing on stderr (no
// progress, no log lines); info shows the progress line; debug names where
// the assets came from; another word is a usage error.
TEST(CliTest, LogLevelsSayWhatTheyPromise) {
  const auto dir = test::OutputDir("log_level");
  const auto collect = [&](const std::string& level, const std::string& name) {
    return RunPacstudio("--log-level " + level + " collect --task push-easy --expert --envs 0:1 --out '" + (dir / name).string() + "'",
                        "env -u DISPLAY -u PACSTUDIO_ASSETS");
  };
  std::filesystem::remove(dir / "quiet.hdf5");
  const auto quiet = collect("quiet", "quiet.hdf5");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  EXPECT_NE(quiet.out.find("1 demos"), std::string::npos) << quiet.out;
  std::filesystem::remove(dir / "info.hdf5");
  const auto info = collect("info", "info.hdf5");
  EXPECT_NE(info.err.find("demos in the file"), std::string::npos) << info.err;
  EXPECT_EQ(info.err.find("debug"), std::string::npos) << info.err;
  std::filesystem::remove(dir / "debug.hdf5");
  const auto debug = collect("debug", "debug.hdf5");
  EXPECT_NE(debug.err.find("debug   assets: "), std::string::npos) << debug.err;
  EXPECT_EQ(RunPacstudio("--log-level loud rollout").exit_code, 2);
}

// --json on collect and dataset validate: one object a script reads, the
// same facts as the text (a damaged file: valid false, its problem, exit 1).
TEST(CliTest, CollectAndValidateSpeakJson) {
  const auto dir = test::OutputDir("json_verbs");
  const auto file = dir / "demos.hdf5";
  std::filesystem::remove(file);
  const auto c = RunPacstudio("collect --task push-easy --expert --envs 0:2 --json --out '" + file.string() + "'", "env -u DISPLAY");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["demos"].get<int>(), 2);
  EXPECT_EQ(cj["source"], "scripted expert");
  const auto v = RunPacstudio("dataset validate --json '" + file.string() + "'");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const auto vj = nlohmann::json::parse(v.out);
  EXPECT_TRUE(vj["valid"].get<bool>());
  EXPECT_EQ(vj["samples"].get<int>(), cj["samples"].get<int>());
  std::ofstream(dir / "cut.hdf5") << "not an HDF5 file";
  const auto bad = RunPacstudio("dataset validate --json '" + (dir / "cut.hdf5").string() + "'");
  EXPECT_EQ(bad.exit_code, 1);
  const auto bj = nlohmann::json::parse(bad.out);
  EXPECT_FALSE(bj["valid"].get<bool>());
  ASSERT_EQ(bj["problems"].size(), 1u);
  EXPECT_NE(bj["problems"][0].get<std::string>().find("cut.hdf5"), std::string::npos);
}

TEST(CliTest, APresetFileIsCheckedBeforeAnyStageRuns) {
  const auto dir = test::OutputDir("preset_bad");
  nlohmann::json smoke;
  std::ifstream(std::string(PACSTUDIO_TEST_ASSET_DIR) + "/presets/smoke.json") >> smoke;
  ASSERT_TRUE(smoke.at("tasks").contains("grasp"));
  const auto write = [&](const std::string& name, const nlohmann::json& j) {
    std::ofstream(dir / name) << j.dump(2);
    return (dir / name).string();
  };
  auto typo = smoke;
  typo["tasks"]["grasp"]["prior"]["epoch"] = 3;
  auto range = smoke;
  range["tasks"]["grasp"]["test_envs"] = 0;
  auto no_nav = smoke;
  no_nav["tasks"].erase("nav");
  auto person = smoke;
  person["tasks"]["grasp"]["demos"]["source"] = "human";
  auto no_model = smoke;
  no_model["tasks"]["grasp"]["demos"]["source"] = "operator";
  for (const auto& [file, task, needle] : {std::tuple<std::string, std::string, std::string>{write("typo.json", typo), "grasp", "unknown key 'tasks.grasp.prior.epoch'"},
                                          {write("range.json", range), "grasp", "test_envs = 0 is not an integer in [1, 10000000]"},
                                          {write("no_nav.json", no_nav), "nav", "has no settings for task nav"},
                                          {write("person.json", person), "grasp", "tasks.grasp.demos.source is 'human', not expert or operator"},
                                          {write("no_model.json", no_model), "grasp", "the grasp task has no operator model"}}) {
    const auto out = dir / ("out_" + std::filesystem::path(file).stem().string());
    ExpectUsageError(RunPacstudio("--gfx egl pipeline --task " + task + " --preset '" + file + "' --out '" + out.string() + "'", "env -u DISPLAY"),
                     needle);
    EXPECT_FALSE(std::filesystem::exists(out)) << "a refused preset wrote " << out;
  }
  ExpectUsageError(RunPacstudio("--gfx egl pipeline --task grasp --preset huge --out '" + (dir / "x").string() + "'", "env -u DISPLAY"),
                   "--preset huge: no preset file");
}

// The regimes (docs/RESULTS.md) are fixed in their files before they run:
// every shipped one reads, and says what it will run.
TEST(CliTest, EveryRegimeIsReadBeforeAnyRunsAndListsWhatItRuns) {
  const auto dir = test::OutputDir("regimes");
  auto r = RunPacstudio("pipeline --regimes all --list --out '" + (dir / "out").string() + "'", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << "--list runs nothing";
  const nlohmann::json list = nlohmann::json::parse(r.out);
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& e : list) by_name[e.at("regime").get<std::string>()] = e.at("settings");
  for (const char* name : {"grasp-expert-30", "push-easy-expert-100", "nav-expert-300", "push-easy-operator-300", "push-hard-operator-300",
                           "nav-unimodal-300", "push-easy-expert-300-n1000", "push-easy-expert-300-n2000", "grasp-expert-300-n1000"}) {
    ASSERT_TRUE(by_name.count(name)) << name << " is not among " << r.out;
  }
  EXPECT_EQ(by_name["push-hard-operator-300"].at("demos").at("source"), "operator");
  EXPECT_EQ(by_name["push-hard-operator-300"].at("task"), "push-hard");
  EXPECT_EQ(by_name["nav-unimodal-300"].at("demos").at("per_env"), 1);
  EXPECT_EQ(by_name["nav-expert-300"].at("demos").at("per_env"), 2);
  EXPECT_EQ(by_name["push-easy-expert-300-n2000"].at("posterior").at("n_envs"), 2000);
  EXPECT_EQ(by_name["grasp-expert-300-n1000"].at("posterior").at("n_envs"), 1000);
  EXPECT_EQ(by_name["grasp-expert-300-n1000"].at("bound").at("samples_per_env"), 10);
  EXPECT_EQ(by_name["grasp-expert-30"].at("demos").at("envs"), nlohmann::json({0, 6}));
  // Shifted: push-easy's demonstrations, push-hard's deployment; a regime of its own task's demos names no demo task.
  ASSERT_TRUE(by_name.count("push-hard-from-easy-300")) << r.out;
  EXPECT_EQ(by_name["push-hard-from-easy-300"].at("task"), "push-hard");
  EXPECT_EQ(by_name["push-hard-from-easy-300"].at("demos").at("task"), "push-easy");
  EXPECT_FALSE(by_name["push-hard-operator-300"].at("demos").contains("task"));
  // A regime that is not one: two tasks, a name that is not its file's.
  nlohmann::json two;
  std::ifstream(std::string(PACSTUDIO_TEST_ASSET_DIR) + "/presets/smoke.json") >> two;
  two["regime"] = "two";
  std::ofstream(dir / "two.json") << two.dump();
  auto one = two;
  one["tasks"] = {{"grasp", two.at("tasks").at("grasp")}};
  one["regime"] = "another";
  std::ofstream(dir / "one.json") << one.dump();
  ExpectUsageError(RunPacstudio("pipeline --regime '" + (dir / "two.json").string() + "' --out '" + (dir / "x").string() + "'", "env -u DISPLAY"),
                   "a regime holds one task");
  ExpectUsageError(RunPacstudio("pipeline --regime '" + (dir / "one.json").string() + "' --out '" + (dir / "x").string() + "'", "env -u DISPLAY"),
                   "'regime' must be the file's name, \"one\"");
  // Demonstrations of a task whose prior cannot run on the regime's: refused before anything runs.
  auto nav = one;
  nav["regime"] = "nav-demos";
  nav["tasks"]["grasp"]["demos"]["task"] = "nav";
  std::ofstream(dir / "nav-demos.json") << nav.dump();
  ExpectUsageError(RunPacstudio("pipeline --regime '" + (dir / "nav-demos.json").string() + "' --out '" + (dir / "x").string() + "'", "env -u DISPLAY"),
                   "tasks.grasp.demos.task: a nav prior cannot run on grasp");
  ExpectUsageError(RunPacstudio("pipeline --regimes grasp-expert-30,none --out '" + (dir / "x").string() + "'", "env -u DISPLAY"),
                   "--regime none: no regime file");
  EXPECT_FALSE(std::filesystem::exists(dir / "x")) << "a refused regime list ran nothing";
}

// The benchmark suite at its smallest, as a user runs it: every figure the
// suite promises is in its JSON, and the scratch demos and priors it trained
// to measure with are gone afterwards (it used to leave 16 MB per run).
TEST(CliTest, BenchSuitePrintsEveryFigureAndLeavesNoScratchFiles) {
  const auto tmp = test::OutputDir("bench_tmp");
  const auto r = RunPacstudio("--gfx egl bench --seconds 0.05 --rollouts 2 --nes-envs 2,3", "env -u DISPLAY TMPDIR='" + tmp.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["render"]["depth_fps_150x150"].get<double>(), 0.0);
  EXPECT_GT(j["render"]["depth_fps_640x480"].get<double>(), 0.0);
  EXPECT_GT(j["physics"]["steps_per_second"].get<double>(), 0.0);
  EXPECT_GT(j["peak_memory_mb"].get<double>(), 0.0);
  for (const char* task : {"grasp", "push-easy", "nav"}) {
    SCOPED_TRACE(task);
    EXPECT_GT(j["expert_rollout"][task]["median_core_seconds"].get<double>(), 0.0);
    for (const char* way : {"unbatched", "batched"}) {
      SCOPED_TRACE(way);
      const auto& p = j["policy_rollouts"][task][way];
      EXPECT_GT(p["core_seconds_per_rollout"].get<double>(), 0.0);
      EXPECT_GT(p["core_seconds_per_decision"].get<double>(), 0.0);
      EXPECT_GT(p["time_per_decision"]["decide"].get<double>(), 0.0);
      EXPECT_GT(p["time_per_decision"]["observe"].get<double>(), 0.0);
      EXPECT_GT(p["rollouts_per_second_threads_1"].get<double>(), 0.0);
      const std::string every_core = "rollouts_per_second_threads_" + std::to_string(std::max(1u, std::thread::hardware_concurrency()));
      ASSERT_TRUE(p.contains(every_core)) << p.dump();
      EXPECT_GT(p[every_core].get<double>(), 0.0);
    }
    EXPECT_EQ(j["policy_rollouts"][task]["unbatched"]["batch"], 1);
    EXPECT_GT(j["policy_rollouts"][task]["core_seconds_per_decision_ratio"].get<double>(), 0.0);
    EXPECT_GT(j["decoder"][task]["decoder_ms_one_observation"].get<double>(), 0.0);
    EXPECT_GT(j["decoder"][task]["decoder_ms_per_observation_in_batch"].get<double>(), 0.0);
    EXPECT_EQ(j["priors"][task], "scratch: 2 epochs on 4 expert demos");
  }
  ASSERT_EQ(j["nes_epoch"].size(), 2u);
  EXPECT_EQ(j["nes_epoch"][0]["rollouts"], 4);
  EXPECT_EQ(j["nes_epoch"][1]["rollouts"], 6);
  std::string left;
  for (const auto& e : std::filesystem::directory_iterator(tmp)) left += e.path().filename().string() + " ";
  EXPECT_TRUE(left.empty()) << "left in TMPDIR: " << left;
}

// bench train-prior measures training with large blocks kept and, in a
// child process of its own, with glibc's defaults, side by side in one run;
// a user who chose glibc's defaults gets those alone, labelled so.
TEST(CliTest, BenchTrainPriorMeasuresBothMallocsInOneRun) {
  const auto tmp = test::OutputDir("bench_train_tmp");
  const std::string env = "env -u DISPLAY -u PACSTUDIO_MALLOC TMPDIR='" + tmp.string() + "'";
  auto r = RunPacstudio("--gfx egl bench train-prior --task grasp --rollouts 4 --seconds 0.05", env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out).at("train_prior");
  EXPECT_EQ(j.at("malloc"), "large blocks kept");
  ASSERT_TRUE(j.contains("system_malloc")) << j.dump();
  const nlohmann::json system = j.at("system_malloc");
  EXPECT_EQ(system.at("malloc"), "glibc's defaults");
  EXPECT_EQ(system.at("samples_per_epoch"), j.at("samples_per_epoch"));
  for (const nlohmann::json& run : {j, system}) {
    EXPECT_GT(run.at("samples_per_second_threads_1").get<double>(), 0.0);
    EXPECT_GE(run.at("epochs_threads_1").get<int>(), 3);
  }
  r = RunPacstudio("--gfx egl bench train-prior --task grasp --rollouts 4 --seconds 0.05", "env -u DISPLAY PACSTUDIO_MALLOC=system TMPDIR='" + tmp.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out).at("train_prior");
  EXPECT_EQ(j.at("malloc"), "glibc's defaults");
  EXPECT_FALSE(j.contains("system_malloc"));
  EXPECT_TRUE(std::filesystem::is_empty(tmp)) << "scratch files left in TMPDIR";
}

// The bound calculator: the figures of the hand-computed case in bounds_test, and named domain errors.
TEST(CliTest, BoundPrintsTheGuaranteeAndNamesBadArguments) {
  const auto r = RunPacstudio("bound --kl 5.3 --emp-cost 0.07 --n-envs 1000 --samples 10000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("R").get<double>(), 0.0070787777608484657524, 1e-12);
  EXPECT_NEAR(j.at("maurer").get<double>(), 0.15413547266669668952, 1e-12);
  EXPECT_NEAR(j.at("c_bar").get<double>(), 0.08038454798536318549, 1e-10);
  EXPECT_NEAR(j.at("c_bound").get<double>(), 0.13398606193442393179, 1e-10);
  // One loss, one bound: a "guaranteed success" only where the cost is the failure indicator, which the calculator cannot know.
  EXPECT_FALSE(j.contains("guaranteed_success"));
  EXPECT_DOUBLE_EQ(j.at("probability").get<double>(), 0.99);
  EXPECT_EQ(j.at("delta").get<double>(), 0.009);  // the paper's deltas by default
  EXPECT_EQ(j.at("delta_prime").get<double>(), 0.001);
  // With the failure rate of the same samples: both bounds, the deltas split, the probability both hold.
  const auto both = RunPacstudio("bound --kl 5.3 --emp-cost 0.07 --emp-failure 0.1 --n-envs 1000 --samples 10000 --json");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const auto g = nlohmann::json::parse(both.out);
  EXPECT_DOUBLE_EQ(g.at("split").at("delta_each").get<double>(), 0.0045);
  EXPECT_DOUBLE_EQ(g.at("probability_both").get<double>(), 0.99);
  EXPECT_LT(g.at("guaranteed_success").get<double>(), 1.0 - g.at("cost_bound").get<double>());
  EXPECT_GT(g.at("cost_bound").get<double>(), 0.13398606193442393179) << "half the deltas loosen the cost bound";
  const auto text = RunPacstudio("bound --kl 5.3 --emp-cost 0.07 --emp-failure 0.1 --n-envs 1000 --samples 10000");
  EXPECT_NE(text.out.find("both hold with probability 0.9900"), std::string::npos) << text.out;
  ExpectUsageError(RunPacstudio("bound --kl 1 --emp-cost 0.1 --n-envs 0 --samples 100"), "N = 0");
  ExpectUsageError(RunPacstudio("bound --kl 1 --emp-cost 0.1 --n-envs 10 --samples 0"), "L (samples) = 0");
  ExpectUsageError(RunPacstudio("bound --kl 1 --emp-cost 0.1 --n-envs 10 --samples 10 --delta 1.2"), "delta = 1.2 is not in (0, 1)");
  ExpectUsageError(RunPacstudio("bound --kl 1 --emp-cost 0.1 --n-envs 10 --samples 10 --delta-prime 0"), "delta' = 0");
}

// The guarantee planner as a user asks it: of the shipped grasp posterior
// (its certificate's rates, its own N's guarantee to the certificate's
// value) and of assumed values; its N checked with the bound calculator, an
// independent path to the same formulas, at N and N - 1.
TEST(CliTest, PlanFindsTheEnvironmentsATargetNeedsOrSaysNoneDo) {
  const std::string shipped = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/../docs/results/paper-2026-12-16/grasp/posterior";
  const auto dir = test::OutputDir("plan");
  const std::string png = (dir / "plan.png").string();
  auto r = RunPacstudio("--gfx egl plan --target-success 0.9 --posterior '" + shipped + "' --figure '" + png + "' --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto cert = test::ReadJson(shipped + "/certificate.json");
  const auto& in = j.at("inputs");
  EXPECT_EQ(in.at("samples_per_env"), 20);  // the certificate's m
  EXPECT_DOUBLE_EQ(in.at("emp_failure").get<double>(), 418.0 / 10000.0);
  EXPECT_TRUE(in.at("costs_binary").get<bool>());
  EXPECT_NEAR(j.at("at_current_n").at("guarantees").at("guaranteed_success").get<double>(), cert.at("statement").at("guaranteed_success").get<double>(), 1e-12);
  const long long n = j.at("answer").at("n_envs").get<long long>();
  EXPECT_TRUE(j.at("answer").at("reachable").get<bool>());
  EXPECT_GT(n, 500) << "the shipped posterior's 0.882 at N = 500 is below the target";
  EXPECT_EQ(j.at("rollouts").get<long long>(), 50 * 2 * n + 20 * n);
  EXPECT_GT(j.at("seconds").get<double>(), 0.0);  // at its fine-tuning's rate
  const auto success_at = [&](long long envs) {
    const auto b = RunPacstudio(Sprintf("bound --kl %.17g --emp-cost %.17g --n-envs %lld --samples %lld --json", in.at("kl").get<double>(),
                                        in.at("emp_cost").get<double>(), envs, 20 * envs));
    EXPECT_EQ(b.exit_code, 0) << b.err;
    return 1.0 - nlohmann::json::parse(b.out).at("c_bound").get<double>();
  };
  EXPECT_GE(success_at(n), 0.9);
  EXPECT_LT(success_at(n - 1), 0.9);
  EXPECT_EQ(ReadRgbPng(png).width, 720);
  // Beyond the empirical rate: no N, exit 1, the limit said.
  r = RunPacstudio("plan --target-success 0.97 --posterior '" + shipped + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("no N reaches it"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tends to 0.9582"), std::string::npos) << r.out;
  // Assumed values, with the time over ranks.
  r = RunPacstudio("plan --target-cost 0.2 --kl 2 --emp-cost 0.1 --emp-failure 0.05 --samples 10 --epochs 20 --rate 10 --ranks 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto k = nlohmann::json::parse(r.out);
  EXPECT_FALSE(k.at("inputs").at("costs_binary").get<bool>());
  EXPECT_DOUBLE_EQ(k.at("seconds").get<double>(), k.at("rollouts").get<double>() / 40.0);
  EXPECT_LE(k.at("answer").at("guarantees").at("cost").at("c_bound").get<double>(), 0.2);
  ExpectUsageError(RunPacstudio("plan --kl 2 --emp-cost 0.1"), "give one target");
  ExpectUsageError(RunPacstudio("plan --target-success 0.9 --kl 2"), "give --posterior DIR, or --kl K and --emp-cost C");
  ExpectUsageError(RunPacstudio("plan --target-success 0.9 --kl 2 --emp-cost 0.1 --samples 0"), "--samples");
}

TEST(CliTest, WindowWithoutDisplaySuggestsEgl) {
  const auto r = RunPacstudio("--gfx window gui --frames 1", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ExpectUsageError(r, "--gfx egl");
  EXPECT_NE(r.err.find("display"), std::string::npos);
}

TEST(CliTest, StudioWithoutDisplayExplainsTheHeadlessWays) {
  const auto r = RunPacstudio("", "env -u DISPLAY -u WAYLAND_DISPLAY");
  ExpectUsageError(r, "no display");
  EXPECT_NE(r.err.find("pacstudio render"), std::string::npos);
}

TEST(CliTest, RenderCreatesMissingFoldersAndNamesUnwritableOnes) {
  const auto dir = test::OutputDir("cli_render") / "deep" / "er";
  const auto r = RunPacstudio("render --scene tabletop --out '" + dir.string() + "'", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"rgb.png", "depth.tiff", "depth_mm.png", "mask.png", "camera.json"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f)) << f;
    EXPECT_NE(r.out.find((dir / f).string()), std::string::npos) << "output does not say where " << f << " went";
  }
  const auto file = test::OutputDir("cli_render_bad") / "a_file";
  std::ofstream(file) << "x";
  const auto bad = RunPacstudio("render --out '" + (file / "out").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(bad.exit_code, 3);  // a resource error (docs/CLI.md)
  EXPECT_NE(bad.err.find((file / "out").string()), std::string::npos) << bad.err;
}

TEST(CliTest, RenderedFilesAgreeWithTheirCalibration) {
  const auto dir = test::OutputDir("cli_render_check");
  ASSERT_EQ(RunPacstudio("render --out '" + dir.string() + "'", "env -u DISPLAY").exit_code, 0);
  std::ifstream f(dir / "camera.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* k : {"width", "height", "fx", "fy", "cx", "cy", "near", "far", "X_WC"}) EXPECT_TRUE(j.contains(k)) << k;
  // The pinhole model from the file alone: the cube's centre and its top face.
  Eigen::Matrix4d X_WC;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X_WC(r, c) = j["X_WC"][r][c].get<double>();
  auto project = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector4d p_C = X_WC.inverse() * p_W.homogeneous();
    return Eigen::Vector2d(j["fx"].get<double>() * p_C.x() / p_C.z() + j["cx"].get<double>(),
                           j["fy"].get<double>() * p_C.y() / p_C.z() + j["cy"].get<double>());
  };
  const DepthImage depth = ReadDepthTiff(dir / "depth.tiff");
  const MaskImage mask = ReadMaskPng(dir / "mask.png");
  ASSERT_EQ(depth.width, j["width"].get<int>());
  std::uint32_t cube_id = 0, table_id = 0;
  for (const auto& [id, name] : j["mask_ids"].items()) {
    if (name == "cube") cube_id = static_cast<std::uint32_t>(std::stoul(id));
    if (name == "table_top") table_id = static_cast<std::uint32_t>(std::stoul(id));
  }
  ASSERT_GT(cube_id, 0u);
  const Eigen::Vector2d c = project({0.5, 0.1, 0.025});
  const int u = static_cast<int>(std::lround(c.x())), v = static_cast<int>(std::lround(c.y()));
  EXPECT_EQ(mask.at(u, v), cube_id);
  double su = 0, sv = 0;
  int n = 0;
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      if (mask.at(x, y) == table_id) {
        ASSERT_NEAR(depth.at(x, y), 0.700, 1e-3);
      }
      if (mask.at(x, y) == cube_id && std::abs(depth.at(x, y) - 0.65) < 1e-3) {
        su += x;
        sv += y;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 0);
  const Eigen::Vector2d top = project({0.5, 0.1, 0.05});
  EXPECT_NEAR(su / n, top.x(), 1.0);
  EXPECT_NEAR(sv / n, top.y(), 1.0);
}

// Valid robots that crashed inspect (a segmentation fault on an empty joint vector): one link, fixed joints only, a link without geometry.
TEST(CliTest, InspectDescribesRobotsWithoutMovingJointsOrGeometry) {
  const auto dir = test::OutputDir("inspect_edge");
  const std::string inertial = "<inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  const std::string box = "<collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision>";
  const struct {
    const char* name;
    std::string xml;
    int links, joints, dof;
  } robots[] = {
      {"single", "<robot name=\"single\"><link name=\"base\">" + inertial + box + "</link></robot>", 1, 0, 0},
      {"fixed", "<robot name=\"fixed\"><link name=\"base\">" + inertial + box + "</link><link name=\"arm\">" + inertial + box +
                    "</link><joint name=\"j\" type=\"fixed\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0 0 0.2\"/></joint></robot>",
       2, 1, 0},
      {"bare", "<robot name=\"bare\"><link name=\"base\">" + inertial + box +
                   "</link><link name=\"empty\"/><joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"empty\"/>"
                   "<axis xyz=\"0 0 1\"/></joint></robot>",
       2, 1, 1},
  };
  for (const auto& robot : robots) {
    SCOPED_TRACE(robot.name);
    const auto file = dir / (std::string(robot.name) + ".urdf");
    std::ofstream(file) << robot.xml;
    auto r = RunPacstudio("inspect '" + file.string() + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["links"].size(), static_cast<std::size_t>(robot.links));
    EXPECT_EQ(j["joints"].size(), static_cast<std::size_t>(robot.joints));
    EXPECT_EQ(j["dof"].get<int>(), robot.dof);
    EXPECT_EQ(j["hold_still_1s_max_joint_drift"].get<double>(), 0.0);
    r = RunPacstudio("inspect '" + file.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("robot '") + robot.name + "'"), std::string::npos) << r.out;
  }
}

TEST(CliTest, InspectDescribesARobotAndHoldsItStill) {
  const std::string urdf = std::string(PACSTUDIO_TEST_ASSET_DIR) + "/robots/panda_like/panda_like.urdf";
  const auto r = RunPacstudio("inspect '" + urdf + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robot"], "panda_like");
  EXPECT_EQ(j["dof"], 8);
  EXPECT_NEAR(j["total_mass_kg"].get<double>(), 18.77, 1e-6);
  EXPECT_LT(j["hold_still_1s_max_joint_drift"].get<double>(), 1e-3);
  bool saw_mimic = false;
  for (const auto& joint : j["joints"]) saw_mimic = saw_mimic || joint.contains("mimic");
  EXPECT_TRUE(saw_mimic);
  const auto text = RunPacstudio("inspect '" + urdf + "'");
  EXPECT_NE(text.out.find("panda_joint4             revolute"), std::string::npos) << text.out;
  // A malformed file is an input error (exit 1) naming the file.
  const auto dir = test::OutputDir("cli_inspect");
  std::ofstream(dir / "bad.urdf") << "<robot name='x'><link name='a'></robot>";
  const auto bad = RunPacstudio("inspect '" + (dir / "bad.urdf").string() + "'");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find((dir / "bad.urdf").string()), std::string::npos) << bad.err;
}

TEST(CliTest, RolloutReportsTheExpertsSuccessAsJson) {
  const auto r = RunPacstudio("rollout --task grasp --policy expert --envs 10:14 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["task"], "grasp");
  EXPECT_EQ(j["policy"], "expert");
  EXPECT_EQ(j["episodes"], 4);
  EXPECT_GE(j["success_rate"].get<double>(), 0.75);
  EXPECT_LE(j["mean_cost"].get<double>(), 0.25);
  ASSERT_EQ(j["per_episode"].size(), 4u);
  EXPECT_EQ(j["per_episode"][0]["index"], 10);
  // The same environments give the same results.
  const auto again = nlohmann::json::parse(RunPacstudio("rollout --task grasp --envs 10:14 --json", "env -u DISPLAY").out);
  EXPECT_EQ(again["per_episode"], j["per_episode"]);
  // Into a file (a headless server's log) the progress comes as whole lines, not terminal redraws.
  const auto logged = RunPacstudio("rollout --task grasp --envs 10:13", "env -u DISPLAY");
  ASSERT_EQ(logged.exit_code, 0) << logged.err;
  EXPECT_NE(logged.out.find("success rate"), std::string::npos) << logged.out;
  EXPECT_EQ(logged.err.find('\r'), std::string::npos) << logged.err;
  std::vector<std::string> progress;
  std::istringstream lines(logged.err);
  for (std::string l; std::getline(lines, l);) {
    if (l.find(" / 3 environments") != std::string::npos) progress.push_back(l);
  }
  ASSERT_FALSE(progress.empty()) << logged.err;
  EXPECT_LE(progress.size(), 3u) << logged.err;
  EXPECT_EQ(progress.front().rfind("grasp expert: ", 0), 0u) << logged.err;
  EXPECT_EQ(progress.back(), "grasp expert: 3 / 3 environments") << logged.err;
}

TEST(CliTest, RolloutWritesAVideoOfItsEpisodes) {
  const auto file = test::OutputDir("rollout_video") / "push.mp4";
  std::filesystem::remove(file);
  const auto r = RunPacstudio("rollout --task push-easy --envs 3:5 --json --video " + file.string(), "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const int frames = j["video"]["frames"].get<int>();
  // 30 frames per simulated second plus half a second of outcome per episode.
  const double seconds = j["physics_steps_per_rollout"].get<double>() * 2 / 240.0;
  EXPECT_NEAR(frames, 30 * seconds + 2 * 16, 4);
  cv::VideoCapture video(file.string());
  ASSERT_TRUE(video.isOpened()) << file;
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 640);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_HEIGHT), 480);
  std::vector<cv::Mat> read;
  for (cv::Mat f; video.read(f);) read.push_back(f.clone());
  ASSERT_EQ(static_cast<int>(read.size()), frames);
  // The arm moves: the first frame and one from the middle of the push differ
  // well beyond compression noise; the outcome frames at the end hold still.
  const double moved = cv::norm(read.front(), read[read.size() / 4], cv::NORM_L1) / static_cast<double>(read.front().total());
  const double held = cv::norm(read[read.size() - 1], read[read.size() - 3], cv::NORM_L1) / static_cast<double>(read.front().total());
  EXPECT_GT(moved, 5.0);
  EXPECT_LT(held, 1.0);
}

TEST(CliTest, RolloutVideoInAnUnwritablePlaceIsNamed) {
  const auto r = RunPacstudio("rollout --task grasp --envs 0:1 --video /proc/nowhere/v.mp4", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 3);  // a resource error (docs/CLI.md)
  EXPECT_NE(r.err.find("/proc/nowhere"), std::string::npos) << r.err;
}

TEST(CliTest, ExportObjectWritesTheMugAUserCanOpenAndBringBack) {
  const auto dir = test::OutputDir("export_object") / "env5";
  const auto r = RunPacstudio("export-object --env 5 --seed 3 --out " + dir.string(), "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find((dir / "object.obj").string()), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "object.json"));
  EXPECT_EQ(j["index"], 5);
  EXPECT_EQ(j["seed"], 3);
  const MugParams p = MugParams::FromJson(j["params"]["mug"]);
  // The drawn mesh, read back by assimp: the mug's height, and its diameter
  // across the body (y; the handle sticks out along +x).
  const auto drawn = LoadMesh(dir / "object.obj");
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& v : drawn->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  EXPECT_NEAR(hi.z() - lo.z(), p.height_m, 1e-4);
  EXPECT_NEAR(hi.y() - lo.y(), 2 * p.radius_m, 1e-3);
  EXPECT_GT(hi.x(), p.radius_m + 0.01);  // the handle
  // The collision pieces cover the same extent, within the chord's overlap.
  const auto collision = LoadMesh(dir / "collision.obj");
  Eigen::Vector3f clo = Eigen::Vector3f::Constant(1e9f), chi = -clo;
  for (const auto& v : collision->vertices) clo = clo.cwiseMin(v), chi = chi.cwiseMax(v);
  EXPECT_NEAR(chi.z() - clo.z(), p.height_m, 1e-3);
  EXPECT_NEAR(chi.y() - clo.y(), 2 * p.radius_m, 3e-3);
  EXPECT_EQ(j["collision_pieces"], 28);
  // Brought back as a user's object, the rim is found where the mug has it.
  const MugModel back = ImportMug(dir / "object.obj", 1.0, 0.3);
  EXPECT_NEAR(back.rim.radius_m, p.radius_m - 0.5 * p.wall_m, 5e-4);
  EXPECT_NEAR(back.rim.height_m, p.height_m, 1e-4);
  ExpectUsageError(RunPacstudio("export-object --task push-easy --out " + dir.string()), "no objects");
}

TEST(CliTest, RolloutRejectsBadRangesTasksAndPolicies) {
  ExpectUsageError(RunPacstudio("rollout --task grasp --envs 5:3"), "--envs '5:3'");
  ExpectUsageError(RunPacstudio("rollout --task grasp --envs 7"), "--envs '7'");
  ExpectUsageError(RunPacstudio("rollout --task grasp --envs -2:4"), "--envs '-2:4'");
  ExpectUsageError(RunPacstudio("rollout --task juggle --envs 0:1"), "unknown task 'juggle'");
  ExpectUsageError(RunPacstudio("rollout --task grasp --policy psychic --envs 0:1"), "unknown policy 'psychic'");
  // The studio's ranges are named by their own options.
  ExpectUsageError(RunPacstudio("gui --task grasp --posterior /nowhere --find-hard 5:3"), "--find-hard '5:3'");
  ExpectUsageError(RunPacstudio("gui --task grasp --find-hard 0:3"), "--find-hard needs --posterior");
  ExpectUsageError(RunPacstudio("gui --task grasp --record-envs 4"), "--record-envs '4'");
}

TEST(CliTest, RenderWritesATasksObservation) {
  const auto dir = test::OutputDir("cli_render_task");
  const auto r = RunPacstudio("render --task grasp --env 3 --out '" + dir.string() + "'", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const DepthImage d = ReadDepthTiff(dir / "depth.tiff");
  EXPECT_EQ(d.width, 128);
  EXPECT_EQ(d.height, 128);
  std::ifstream f(dir / "env.json");
  const auto env = nlohmann::json::parse(f);
  EXPECT_EQ(env["index"], 3);
  EXPECT_TRUE(env["params"].contains("mug"));
  // The mug is in the image, nearer than the table.
  int nearer = 0;
  for (const float v : d.data) nearer += v < 0.699f ? 1 : 0;
  EXPECT_GT(nearer, 20);
}

TEST(CliTest, EglDevicePlatformGivesTheSameImagesAsSurfaceless) {
  // Mesa lists its software rasteriser as EGL device 0; a GPU machine lists its GPUs.
  const auto a = test::OutputDir("cli_egl_surfaceless");
  const auto b = test::OutputDir("cli_egl_device");
  ASSERT_EQ(RunPacstudio("render --out '" + a.string() + "'", "env -u DISPLAY -u PACSTUDIO_EGL_DEVICE").exit_code, 0);
  const auto r = RunPacstudio("render --out '" + b.string() + "'", "env -u DISPLAY PACSTUDIO_EGL_DEVICE=0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("EGL device 0"), std::string::npos) << r.err;
  EXPECT_EQ(ReadDepthTiff(a / "depth.tiff").data, ReadDepthTiff(b / "depth.tiff").data);
  const auto bad = RunPacstudio("render --out '" + b.string() + "'", "env -u DISPLAY PACSTUDIO_EGL_DEVICE=99");
  EXPECT_EQ(bad.exit_code, 3);  // a resource error (docs/CLI.md)
  EXPECT_NE(bad.err.find("PACSTUDIO_EGL_DEVICE=99"), std::string::npos) << bad.err;
}


// docs/RESULTS.md's table is what the kept runs' files say: `results`
// makes it from docs/results, checks the documented rows against it (both
// ways) and every guarantee against its test success, and draws its figures.
// A documented number that no file makes, and a run whose guarantee exceeds
// its test success, are each refused with exit 1, named.
TEST(CliTest, TheResultsTableIsWhatTheKeptFilesSay) {
  const std::string root = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/..";
  const auto dir = test::OutputDir("results");
  const std::string in_root = "cd '" + root + "' && env -u DISPLAY";
  auto r = RunPacstudio("--gfx egl results docs/results --check docs/RESULTS.md --out '" + dir.string() + "'", in_root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rows are what the files make"), std::string::npos) << r.err;
  // The regimes still to run are named; those with a kept run (by name, or by their settings) are not.
  const auto missing_at = r.err.find("regimes with no finished run");
  if (missing_at != std::string::npos) {
    const std::string line = r.err.substr(missing_at, r.err.find('\n', missing_at) - missing_at);
    std::set<std::string> missing;
    std::stringstream names(line.substr(line.find(": ") + 2));
    for (std::string name; std::getline(names, name, ',');) missing.insert(name.substr(name.find_first_not_of(' ')));
    EXPECT_FALSE(missing.empty()) << line;
    for (const auto& name : missing) {  // each a regime file, none a row of the table
      EXPECT_TRUE(std::filesystem::exists(root + "/assets/regimes/" + name + ".json")) << name << " in: " << line;
      EXPECT_EQ(r.out.find("| `" + name + "` |"), std::string::npos) << name << " is missing and a row: " << line;
    }
    for (const char* kept : {"grasp-expert-30", "grasp-expert-300", "push-easy-expert-30", "nav-unimodal-300"}) EXPECT_FALSE(missing.count(kept)) << line;
  }
  // The grasp run of the paper preset is named by the regime whose settings it ran.
  EXPECT_NE(r.out.find("| `grasp-expert-300` | grasp | 300 expert | 500 | 0.896 | 0.948 | 0.0022 | 0.882 | 0.118 | 500 |"), std::string::npos) << r.out;
  std::ifstream table(dir / "table.md");
  std::stringstream t;
  t << table.rdbuf();
  EXPECT_EQ(t.str(), r.out);
  EXPECT_GE(ReadRgbPng((dir / "success_by_regime.png").string()).width, 900);
  EXPECT_TRUE(std::filesystem::exists(dir / "success_by_regime.csv"));
  EXPECT_EQ(ReadRgbPng((dir / "guarantee_against_n.png").string()).height, 440);

  // A documented row that no file makes.
  std::ifstream doc(root + "/docs/RESULTS.md");
  std::stringstream d;
  d << doc.rdbuf();
  std::string text = d.str();
  const std::string row = "| 0.654 | 0.770 | 3.4e-05 | 0.682 |";
  ASSERT_NE(text.find(row), std::string::npos);
  text.replace(text.find(row), row.size(), "| 0.654 | 0.790 | 3.4e-05 | 0.682 |");
  std::ofstream(dir / "RESULTS.md") << text;
  r = RunPacstudio("--gfx egl results docs/results --check '" + (dir / "RESULTS.md").string() + "'", in_root);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("has a row no kept run makes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.790"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lacks the row the files make"), std::string::npos) << r.err;

  // A run whose guarantee is above its test success (a crafted copy of a kept run's files).
  const auto run = dir / "crafted" / "grasp-expert-30";
  std::filesystem::create_directories(run / "grasp" / "prior");
  std::filesystem::copy_file(root + "/docs/results/regimes-2026-12-20/grasp-expert-30/grasp/prior/prior.json", run / "grasp" / "prior" / "prior.json");
  auto results = test::ReadJson(root + "/docs/results/regimes-2026-12-20/grasp-expert-30/results.json");
  results["tasks"][0]["posterior_success"] = 0.5;
  std::ofstream(run / "results.json") << results.dump(1);
  r = RunPacstudio("--gfx egl results '" + (dir / "crafted").string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("the guarantee 0.682 is not at most the posterior's test success 0.500"), std::string::npos) << r.err;
}

// `compare` draws two kept runs' policies in the same test environments
// (by default the first run's samples figures', the hardest for its prior),
// each a 2 x 2 figure, and both runs' NES curves. A run compared with
// itself gives the same counts on both sides: policy k is the same z in
// both, in the same environment. Runs with no task in common, and a
// results.json that reports another posterior than its folder holds, are
// refused, named.
TEST(CliTest, CompareDrawsTwoRunsPoliciesInTheSameEnvironments) {
  const std::string root = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/..";
  const auto dir = test::OutputDir("compare");
  const std::string in_root = "cd '" + root + "' && env -u DISPLAY";
  const std::string a = "docs/results/regimes-2026-12-20/grasp-expert-30", b = "docs/results/regimes-2026-12-20/grasp-expert-100";
  auto r = RunPacstudio("--gfx egl compare " + a + " " + b + " --samples 2 --threads 1 --out '" + (dir / "ab").string() + "'", in_root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = test::ReadJson(dir / "ab" / "comparison.json");
  EXPECT_EQ(j.at("task"), "grasp");
  EXPECT_EQ(j.at("a").at("label"), "grasp-expert-30");
  EXPECT_EQ(j.at("b").at("label"), "grasp-expert-100");
  const auto kept_b = test::ReadJson(root + "/" + b + "/results.json");
  EXPECT_EQ(j.at("b").at("posterior_hash"), kept_b.at("tasks").at(0).at("posterior_hash"));
  EXPECT_EQ(j.at("b").at("guaranteed_success"), kept_b.at("tasks").at(0).at("guaranteed_success"));
  std::vector<long long> expected;
  const auto kept_a = test::ReadJson(root + "/" + a + "/results.json");
  for (const auto& f : kept_a.at("tasks").at(0).at("figures")) {
    if (f.contains("env")) expected.push_back(f.at("env").get<long long>());
  }
  ASSERT_FALSE(expected.empty());
  ASSERT_EQ(j.at("envs").size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& e = j.at("envs").at(i);
    EXPECT_EQ(e.at("env").get<long long>(), expected[i]);
    const auto png = ReadRgbPng((dir / "ab" / e.at("figure").get<std::string>()).string());
    EXPECT_EQ(png.width, 1200);
    EXPECT_EQ(png.height, 900);
    for (const char* side : {"a", "b"}) {
      for (const char* kind : {"prior_successes", "posterior_successes"}) EXPECT_LE(e.at(side).at(kind).get<int>(), 2) << side << " " << kind;
    }
  }
  EXPECT_EQ(ReadRgbPng((dir / "ab" / "grasp_compare_training.png").string()).height, 400);
  std::ifstream csv(dir / "ab" / "grasp_compare_training.csv");
  std::stringstream c;
  c << csv.rdbuf();
  EXPECT_NE(c.str().find("grasp-expert-100"), std::string::npos);

  // A run against itself, in one named environment.
  r = RunPacstudio("--gfx egl compare " + a + " " + a + " --env " + std::to_string(expected.front()) + " --samples 6 --threads 1 --out '" +
                       (dir / "aa").string() + "'",
                   in_root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto self = test::ReadJson(dir / "aa" / "comparison.json");
  EXPECT_EQ(self.at("a").at("label"), "grasp-expert-30 (first)");
  ASSERT_EQ(self.at("envs").size(), 1u);
  EXPECT_EQ(self.at("envs").at(0).at("a"), self.at("envs").at(0).at("b"));

  // No task in common.
  r = RunPacstudio("--gfx egl compare " + a + " docs/results/regimes-2026-12-20/push-easy-expert-30 --out '" + (dir / "x").string() + "'", in_root);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("share no task"), std::string::npos) << r.err;

  // A results.json of another posterior than the folder's.
  const auto crafted = dir / "crafted";
  std::filesystem::create_directories(crafted);
  std::filesystem::copy(root + "/" + a + "/grasp", crafted / "grasp", std::filesystem::copy_options::recursive);
  auto results = test::ReadJson(root + "/" + a + "/results.json");
  results["tasks"][0]["posterior_hash"] = "fnv1a64:0000000000000000";
  std::ofstream(crafted / "results.json") << results.dump(1);
  r = RunPacstudio("--gfx egl compare '" + crafted.string() + "' " + b + " --out '" + (dir / "y").string() + "'", in_root);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("reports another posterior than"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pac
