// The rollout pool: real rollouts of a real (small) prior, the same outcomes
// with one worker and with two, equal to rolling out by hand; and a
// checkpoint that does not load is named.
#include "core/learn/rollout_pool.h"

#include <gtest/gtest.h>

#include "core/learn/prior.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

TEST(RolloutPoolTest, OutcomesDoNotDependOnTheNumberOfWorkers) {
  const auto dir = test::OutputDir("pool");
  std::string error;
  ASSERT_FALSE(test::TrainSmallPrior(dir, "push-easy", 3, &error).empty()) << error;
  std::vector<CostQuery> queries;
  for (int i = 0; i < 6; ++i) queries.push_back({i % 3, EpisodeLatent(9, i, 5)});
  std::vector<EpisodeTrace> one, two;
  {
    RolloutPool pool(dir / "prior", kTrainStream, 1);
    EXPECT_EQ(pool.task(), "push-easy");
    one = pool.Run(queries);
  }
  std::size_t reported = 0;
  {
    RolloutPool pool(dir / "prior", kTrainStream, 2);
    EXPECT_EQ(pool.threads(), 2);
    two = pool.Run(queries, nullptr, [&](std::size_t done, std::size_t total) {
      EXPECT_EQ(total, queries.size());
      reported = done;
    });
  }
  EXPECT_EQ(reported, queries.size());
  ASSERT_EQ(one.size(), queries.size());
  ASSERT_EQ(two.size(), queries.size());
  // By hand, on this thread.
  EglContext context;
  Renderer renderer;
  const PriorPolicy prior = PriorPolicy::Load(dir / "prior");
  const auto task = MakeTask("push-easy");
  bool paths_differ = false;
  for (std::size_t k = 0; k < queries.size(); ++k) {
    auto env = task->Make(task->Sample(kTrainStream, queries[k].env), &renderer);
    const EpisodeTrace t = RunEpisode(*env, [&](const Observation& o) { return prior.Act(o, queries[k].z); });
    EXPECT_TRUE(one[k].finished);
    EXPECT_EQ(one[k].cost, two[k].cost) << k;
    EXPECT_EQ(one[k].path, two[k].path) << k;
    EXPECT_EQ(one[k].cost, t.cost) << k;
    EXPECT_EQ(one[k].path, t.path) << k;
    if (k > 0 && one[k].path != one[0].path) paths_differ = true;
  }
  EXPECT_TRUE(paths_differ) << "every query gave the same path: the latents or environments were not used";
}

TEST(RolloutPoolTest, ACheckpointThatDoesNotLoadIsNamed) {
  const auto dir = test::OutputDir("pool_bad");
  try {
    RolloutPool pool(dir / "nothing", kTrainStream, 2);
    ADD_FAILURE() << "no error";
  } catch (const PriorError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing/prior.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pac
