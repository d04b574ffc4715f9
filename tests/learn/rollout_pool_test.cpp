// The rollout pool: real rollouts of a real (small) prior, the same outcomes
// with one worker and with two, equal to rolling out by hand; and a
// checkpoint that does not load is named.
#include "core/learn/rollout_pool.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/learn/prior.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/scene/mesh_io.h"
#include "core/tasks/mug.h"
#include "core/util/rng.h"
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

// A prior trained on demonstrations of imported meshes is rolled out on those
// meshes (the dataset's task options, carried by the checkpoint), by the pool
// and by the rollout verb, not on procedural mugs.
TEST(RolloutPoolTest, APriorRunsOnTheObjectsItsDemonstrationsWereRecordedWith) {
  const auto dir = test::OutputDir("pool_objects");
  Rng rng(5);
  std::filesystem::create_directories(dir / "mugs");
  for (int k = 0; k < 3; ++k) WriteObj(dir / "mugs" / ("mug_" + std::to_string(k) + ".obj"), BuildMug(MugParams::Sample(rng)).mesh);
  auto r = test::RunPacstudio("collect --expert --task grasp --objects '" + (dir / "mugs").string() + "' --envs 0:2 --per-env 2 --out '" +
                                  (dir / "demos.hdf5").string() + "'",
                              "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunPacstudio("train-prior --dataset '" + (dir / "demos.hdf5").string() + "' --out '" + (dir / "prior").string() + "' --epochs 2",
                         "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<CostQuery> queries;
  for (int i = 0; i < 4; ++i) queries.push_back({i, EpisodeLatent(3, i, 10)});
  std::vector<EpisodeTrace> pooled;
  {
    RolloutPool pool(dir / "prior", kTrainStream, 1);
    EXPECT_EQ(pool.task_options().objects_dir, (dir / "mugs").string());
    pooled = pool.Run(queries);
  }
  EglContext context;
  Renderer renderer;
  const PriorPolicy prior = PriorPolicy::Load(dir / "prior");
  TaskOptions options;
  options.objects_dir = (dir / "mugs").string();
  const auto imported = MakeTask("grasp", options), procedural = MakeTask("grasp");
  bool differs_from_procedural = false;
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const auto run = [&](const Task& task) {
      auto env = task.Make(task.Sample(kTrainStream, queries[k].env), &renderer);
      return RunEpisode(*env, [&](const Observation& o) { return prior.Act(o, queries[k].z); });
    };
    EXPECT_EQ(pooled[k].path, run(*imported).path) << k;
    if (run(*procedural).path != pooled[k].path) differs_from_procedural = true;
  }
  EXPECT_TRUE(differs_from_procedural) << "the imported and the procedural mugs gave the same rollouts: the test shows nothing";
  r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + (dir / "prior").string() + "' --envs 0:1 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("task_config").at("objects").get<std::string>(), (dir / "mugs").string());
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
