#include "core/tasks/push_task.h"

#include <gtest/gtest.h>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"

namespace pac {
namespace {

// The expert on environments 0..199, demo = index mod 2 (both strategies 100 times).
int ExpertSuccesses(const PushTask& task, std::vector<int>& failed) {
  int successes = 0;
  for (int i = 0; i < 200; ++i) {
    auto env = task.Make(task.Sample(0, i), nullptr);
    while (!env->done()) env->Act(task.ExpertAction(*env, i % 2));
    if (env->success()) {
      ++successes;
      EXPECT_EQ(env->cost(), 0.0);
    } else {
      failed.push_back(i);
      EXPECT_GT(env->cost(), 0.0);
      EXPECT_LE(env->cost(), 1.0);
    }
  }
  return successes;
}

TEST(PushTaskTest, ExpertSucceedsOnAtLeast90PercentOfEasyEnvironments) {
  std::vector<int> failed;
  EXPECT_GE(ExpertSuccesses(PushTask(false), failed), 180) << ::testing::PrintToString(failed);
}

TEST(PushTaskTest, ExpertSucceedsOnAtLeast80PercentOfHardEnvironments) {
  std::vector<int> failed;
  EXPECT_GE(ExpertSuccesses(PushTask(true), failed), 160) << ::testing::PrintToString(failed);
}

TEST(PushTaskTest, ObservationsAndDeterminism) {
  EglContext context;
  Renderer renderer;
  const PushTask task(true);
  const EnvSpec spec = task.Sample(2, 9);
  auto run = [&] {
    auto env = task.Make(spec, &renderer);
    const Observation& obs = env->Observe();
    EXPECT_EQ(obs.depth.width, 150);
    EXPECT_EQ(obs.state.size(), 12);  // x, y and a 5-step history
    for (int k = 0; k < 5; ++k) env->Act(task.ExpertAction(*env, 1));
    return env;
  };
  auto a = run(), b = run();
  const int box = a->scene().BodyIndex("box");
  EXPECT_EQ(a->world().BodyPose(box).matrix(), b->world().BodyPose(box).matrix());
  EXPECT_EQ(a->cost(), b->cost());
  // The two strategies push differently.
  auto c = task.Make(spec, &renderer);
  for (int k = 0; k < 5; ++k) c->Act(task.ExpertAction(*c, 0));
  EXPECT_NE(c->world().BodyPose(box).matrix(), a->world().BodyPose(box).matrix());
}

TEST(PushTaskTest, TheGripperStaysThreeCentimetresOpenWhilePushing) {
  const PushTask task(false);
  auto env = task.Make(task.Sample(0, 2), nullptr);
  double widest = 0.0, narrowest = 1.0;
  while (!env->done()) {
    env->Act(task.ExpertAction(*env, 0));
    const double finger = env->world().JointPositions(0)[7];  // each finger, 1.5 cm for 3 cm
    widest = std::max(widest, finger);
    narrowest = std::min(narrowest, finger);
  }
  EXPECT_NEAR(widest, 0.015, 1e-3);
  EXPECT_NEAR(narrowest, 0.015, 1e-3);
}

TEST(PushTaskTest, SamplesFollowTheEasyAndHardRanges) {
  for (int i = 0; i < 100; ++i) {
    const auto easy = PushTask(false).Sample(0, i).params, hard = PushTask(true).Sample(0, i).params;
    EXPECT_GE(easy["start"][0].get<double>(), 0.55);
    EXPECT_LE(std::abs(easy["start"][1].get<double>()), 0.10);
    EXPECT_GE(hard["start"][0].get<double>(), 0.50);
    EXPECT_LE(std::abs(hard["start"][1].get<double>()), 0.15);
    EXPECT_LE(std::abs(hard["start"][2].get<double>()), M_PI / 4);
    EXPECT_GE(easy["box"]["mass_kg"].get<double>(), 0.1);
    EXPECT_LE(easy["box"]["width_m"].get<double>(), 0.10);
  }
}

}  // namespace
}  // namespace pac
