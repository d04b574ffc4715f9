// The rollout pool: real rollouts of a real (small) prior, the same outcomes
// with one worker and with two, equal to rolling out by hand; and a
// checkpoint that does not load is named.
#include "core/learn/rollout_pool.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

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

// Lockstep batches change no outcome: each task's 50 rollouts (environments
// in pairs, so that latents share an observation at the start) give the
// same costs, paths and decisions, bit for bit, one at a time on one worker
// and 16 at a time on two, and with a batch of 7 whose members change as
// episodes of different lengths leave and join. The default batch is 16,
// and 1 for grasp.
TEST(RolloutPoolTest, OutcomesDoNotDependOnTheBatch) {
  for (const std::string task : {"grasp", "push-easy", "nav"}) {
    const auto dir = test::OutputDir("pool_batch_" + task);
    std::string error;
    ASSERT_FALSE(test::TrainSmallPrior(dir, task, 2, &error).empty()) << error;
    std::vector<CostQuery> queries;
    RolloutPool alone(dir / "prior", kValidStream, 1);
    for (int i = 0; i < 50; ++i) queries.push_back({i / 2, EpisodeLatent(21, i, alone.latent_dim())});
    alone.set_batch(1);
    const auto one = alone.Run(queries);
    RolloutPool batched(dir / "prior", kValidStream, 2);
    EXPECT_EQ(batched.batch(), task == "grasp" ? 1 : 16);  // one decision a rollout: nothing to batch by default
    batched.set_batch(16);
    const auto sixteen = batched.Run(queries);
    batched.set_batch(7);
    const auto seven = batched.Run(queries);
    std::set<int> lengths;
    for (std::size_t k = 0; k < queries.size(); ++k) {
      ASSERT_TRUE(one[k].finished) << task << " " << k;
      EXPECT_EQ(one[k].cost, sixteen[k].cost) << task << " " << k;
      EXPECT_EQ(one[k].path, sixteen[k].path) << task << " " << k;
      EXPECT_EQ(one[k].actions, sixteen[k].actions) << task << " " << k;
      EXPECT_EQ(one[k].cost, seven[k].cost) << task << " " << k;
      EXPECT_EQ(one[k].path, seven[k].path) << task << " " << k;
      lengths.insert(one[k].decisions);
    }
    if (task != "grasp") {
      EXPECT_GT(lengths.size(), 1u) << task << ": every episode as long: no batch changed its members";
    }
  }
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

// One rollout path: `rollout --policy prior --seed 2` (its latents
// EpisodeLatent(2, i), eval's prior latents on the test stream) gives, episode
// by episode, the pool's outcomes; so does the expert, through the pool and
// through `rollout --policy expert`; and the hooks see every episode once, in order.
TEST(RolloutPoolTest, TheRolloutVerbEvalAndThePoolGiveTheSameOutcomes) {
  const auto dir = test::OutputDir("pool_one_path");
  std::string error;
  ASSERT_FALSE(test::TrainSmallPrior(dir, "push-easy", 3, &error).empty()) << error;
  std::vector<CostQuery> queries;
  for (int i = 0; i < 4; ++i) queries.push_back({i, EpisodeLatent(kTestStream, i, 5)});
  std::vector<std::size_t> begun, ended;
  EpisodeHooks hooks;
  hooks.begin = [&](std::size_t k, Environment& env, Renderer&) {
    EXPECT_EQ(env.spec().index, queries[k].env);
    begun.push_back(k);
  };
  hooks.end = [&](std::size_t k, Environment& env, Renderer&) {
    EXPECT_TRUE(env.done());
    ended.push_back(k);
  };
  RolloutPool pool(dir / "prior", kTestStream, 1);
  const auto traces = pool.Run(queries, nullptr, {}, hooks);
  EXPECT_EQ(begun, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(ended, begun);
  auto r = test::RunPacstudio("rollout --task push-easy --policy prior --seed 2 --threads 2 --checkpoint '" + (dir / "prior").string() +
                                  "' --envs 0:4 --json",
                              "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto verb = nlohmann::json::parse(r.out);
  EXPECT_EQ(verb.at("threads"), 2);
  ASSERT_EQ(verb.at("per_episode").size(), queries.size());
  bool paths_differ = false;
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const auto& e = verb.at("per_episode")[k];
    EXPECT_EQ(e.at("index").get<long long>(), queries[k].env);
    EXPECT_EQ(e.at("success").get<bool>(), traces[k].success) << k;
    EXPECT_EQ(e.at("cost").get<double>(), traces[k].cost) << k;
    EXPECT_EQ(e.at("z").get<std::vector<double>>(), std::vector<double>(queries[k].z.data(), queries[k].z.data() + 5)) << k;
    if (traces[k].path != traces[0].path) paths_differ = true;
  }
  EXPECT_TRUE(paths_differ) << "every episode took the same path: the latents or environments were not used";

  // The expert, through the pool and the verb, against the task's expert by hand.
  const auto expert = RolloutPool::Expert("push-easy", {}, kValidStream, 2);
  EXPECT_TRUE(expert->expert());
  std::vector<CostQuery> demos;
  for (int i = 0; i < 3; ++i) demos.push_back({i, Eigen::VectorXd()});
  const auto pooled = expert->Run(demos);
  r = test::RunPacstudio("rollout --task push-easy --policy expert --seed 3 --envs 0:3 --json", "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto expert_verb = nlohmann::json::parse(r.out);
  EglContext context;
  Renderer renderer;
  const auto task = MakeTask("push-easy");
  for (std::size_t k = 0; k < demos.size(); ++k) {
    auto env = task->Make(task->Sample(kValidStream, demos[k].env), &renderer);
    const EpisodeTrace t = RunEpisode(*env, [&](const Observation&) { return task->ExpertAction(*env, static_cast<int>(k % 2)); });
    EXPECT_EQ(pooled[k].path, t.path) << k;
    EXPECT_EQ(expert_verb.at("per_episode")[k].at("cost").get<double>(), t.cost) << k;
    EXPECT_EQ(expert_verb.at("per_episode")[k].at("demo").get<int>(), static_cast<int>(k % 2)) << k;
  }
  EXPECT_THROW(expert->Run({{0, Eigen::VectorXd::Zero(5)}}), PriorError);  // the expert takes no latent
}

// The one rule for a learned policy's environments: the recorded options,
// unless the user's name a mesh folder or a room file.
TEST(RolloutPoolTest, TheUsersOptionsWinOnlyWhenTheyNameSomething) {
  TaskOptions recorded, given;
  recorded.config_file = "room.json";
  EXPECT_EQ(RolloutTaskOptions(recorded, given).config_file, "room.json");
  given.object_scale = 0.001;  // a scale alone names no meshes
  EXPECT_EQ(RolloutTaskOptions(recorded, given).config_file, "room.json");
  given.objects_dir = "mugs";
  EXPECT_EQ(RolloutTaskOptions(recorded, given).objects_dir, "mugs");
  EXPECT_EQ(RolloutTaskOptions(recorded, given).config_file, "");
}

}  // namespace
}  // namespace pac
