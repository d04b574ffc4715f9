#include "core/tasks/operator.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/tasks/push_task.h"
#include "core/util/error.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

// The actions of the expert's demo `demo` in environment `spec`.
std::vector<Eigen::VectorXf> ExpertActions(const Task& task, const EnvSpec& spec, int demo) {
  auto env = task.Make(spec, nullptr);
  std::vector<Eigen::VectorXf> out;
  while (!env->done()) {
    out.push_back(task.ExpertAction(*env, demo).cast<float>());
    env->Act(out.back().cast<double>());
  }
  return out;
}

// The largest difference between two action sequences, step by step (a
// missing step counts as the other's whole action).
double LargestDifference(const std::vector<Eigen::VectorXf>& a, const std::vector<Eigen::VectorXf>& b) {
  double worst = 0.0;
  for (std::size_t t = 0; t < std::max(a.size(), b.size()); ++t) {
    const Eigen::VectorXf x = t < a.size() ? a[t] : Eigen::VectorXf::Zero(2);
    const Eigen::VectorXf y = t < b.size() ? b[t] : Eigen::VectorXf::Zero(2);
    worst = std::max(worst, static_cast<double>((x - y).cwiseAbs().maxCoeff()));
  }
  return worst;
}

TEST(OperatorTest, PushDemosSucceedDifferFromTheExpertsAndReplayExactly) {
  for (const bool hard : {false, true}) {
    const PushTask task(hard);
    const OperatorConfig config;
    int kept = 0, attempts = 0;
    for (int i = 0; i < 12; ++i) {
      const EnvSpec spec = task.Sample(kDemoStream, i);
      const OperatorDemo d = RunOperatorDemo(task, spec, config, 7);
      attempts += d.attempts;
      ASSERT_GE(d.attempts, 1);
      ASSERT_LE(d.attempts, config.max_attempts);
      EXPECT_GT(d.ticks, 0);
      // The person's time: at least the decisions' simulated time.
      EXPECT_GE(d.seconds, 0.2 * static_cast<double>(d.episode.actions.size()));
      if (!d.success) continue;
      ++kept;
      // Not the expert's: both of its strategies act otherwise somewhere, by more than a millimetre.
      for (int demo = 0; demo < 2; ++demo) {
        EXPECT_GT(LargestDifference(d.episode.actions, ExpertActions(task, spec, demo)), 1e-3) << task.name() << " env " << i;
      }
      // The stored actions (float32) done again give the same episode.
      auto env = task.Make(spec, nullptr);
      for (const auto& a : d.episode.actions) {
        ASSERT_FALSE(env->done());
        env->Act(a.cast<double>());
      }
      EXPECT_TRUE(env->done() && env->success()) << task.name() << " env " << i << ": the replay ends otherwise";
    }
    // A person keeps most environments, with some attempts thrown away along the way.
    EXPECT_GE(kept, 9) << task.name();
    EXPECT_GE(attempts, kept) << task.name();
  }
}

TEST(OperatorTest, TheSameSeedGivesTheSameDemoAndAnotherSeedAnother) {
  const PushTask task(false);
  const EnvSpec spec = task.Sample(kDemoStream, 3);
  const OperatorDemo a = RunOperatorDemo(task, spec, OperatorConfig{}, 11);
  const OperatorDemo b = RunOperatorDemo(task, spec, OperatorConfig{}, 11);
  ASSERT_EQ(a.episode.actions.size(), b.episode.actions.size());
  for (std::size_t t = 0; t < a.episode.actions.size(); ++t) EXPECT_EQ(a.episode.actions[t], b.episode.actions[t]) << t;
  EXPECT_EQ(a.seconds, b.seconds);
  EXPECT_GT(LargestDifference(a.episode.actions, RunOperatorDemo(task, spec, OperatorConfig{}, 12).episode.actions), 1e-4);
  EXPECT_GT(LargestDifference(a.episode.actions, RunOperatorDemo(task, spec, OperatorConfig{}, 11, 1).episode.actions), 1e-4)
      << "the second demo of an environment has its own draws";
}

TEST(OperatorTest, EveryDrawComesFromANamedImperfection) {
  // Without its imperfections (no delay, tremor, aim error or pauses) the
  // operator is a deterministic controller: every seed gives the same demo.
  // (It is no better for that: where it fails, it fails every attempt the same way.)
  OperatorConfig perfect;
  perfect.reaction_delay_s = 0.0;
  perfect.tremor_mps = 0.0;
  perfect.aim_offset_m = perfect.aim_direction_rad = 0.0;
  perfect.hesitation_rate_hz = 0.0;
  const PushTask task(true);
  for (int i = 0; i < 3; ++i) {
    const EnvSpec spec = task.Sample(kDemoStream, i);
    const OperatorDemo a = RunOperatorDemo(task, spec, perfect, 1), b = RunOperatorDemo(task, spec, perfect, 2);
    EXPECT_EQ(LargestDifference(a.episode.actions, b.episode.actions), 0.0) << "env " << i;
    EXPECT_EQ(a.attempts, b.attempts);
    EXPECT_GT(LargestDifference(RunOperatorDemo(task, spec, OperatorConfig{}, 1).episode.actions,
                                RunOperatorDemo(task, spec, OperatorConfig{}, 2).episode.actions), 1e-4) << "env " << i;
  }
}

TEST(OperatorTest, ConfigurationErrorsNameTheFileAndTheKey) {
  const auto dir = test::OutputDir("operator_config");
  const auto write = [&](const std::string& name, const std::string& text) {
    const auto f = dir / name;
    std::ofstream(f) << text;
    return f;
  };
  const auto expect_error = [](const std::filesystem::path& f, const std::string& what) {
    try {
      OperatorConfig::Load(f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error(write("unknown.json", R"({"reaction_delay": 0.3})"), "unknown key 'reaction_delay'");
  expect_error(write("range.json", R"({"speed_limit_mps": -1})"), "'speed_limit_mps' must be in [");
  expect_error(write("type.json", R"({"tremor_mps": "a lot"})"), "'tremor_mps' must be a number");
  expect_error(write("attempts.json", R"({"max_attempts": 0.5})"), "'max_attempts' must be an integer");
  expect_error(write("pause.json", R"({"hesitation_min_s": 2, "hesitation_max_s": 1})"), "'hesitation_max_s' is below");
  expect_error(write("broken.json", R"({"damping": )"), "not JSON");
  expect_error(dir / "missing.json", "cannot be read");
  // What a file sets is read; the rest keeps its default; the JSON form reads back the same.
  const OperatorConfig c = OperatorConfig::Load(write("good.json", R"({"reaction_delay_s": 0.4, "max_attempts": 3})"));
  EXPECT_EQ(c.reaction_delay_s, 0.4);
  EXPECT_EQ(c.max_attempts, 3);
  EXPECT_EQ(c.speed_limit_mps, OperatorConfig{}.speed_limit_mps);
  EXPECT_EQ(OperatorConfig::FromJson(c.ToJson(), "round trip").ToJson(), c.ToJson());
}

}  // namespace
}  // namespace pac
