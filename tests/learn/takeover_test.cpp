// Taking over a policy and learning from the correction, as a user does it
// headless: the real binary, a fake spacenavd, a real prior and dataset.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/learn/prior.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/tasks/task.h"
#include "core/util/rng.h"
#include "datasets/hdf5_dataset.h"
#include "tests/support/fake_spacenavd.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& f) {
  nlohmann::json j;
  std::ifstream(f) >> j;
  return j;
}

TEST(TakeoverTest, ACorrectionHoldsThePolicysPartThenTheDevicesAndRetrainsFromTheCheckpoint) {
  const auto dir = test::OutputDir("takeover");
  std::string error;
  const auto prior = test::TrainSmallPrior(dir, "push-easy", 3, &error);
  ASSERT_FALSE(prior.empty()) << error;
  const auto demos = dir / "demos.hdf5";

  // The prior drives push-easy's environment 5 for 3 decisions; then the puck, pushed fully forward, drives it home.
  const auto socket = test::FakeSpacenavd::SocketPath("takeover");
  test::FakeSpacenavd daemon(socket);
  daemon.AddMotion(0.0, 8.0, {0, 0, -350, 0, 0, 0});
  daemon.Start();
  const auto r = test::RunPacstudio("teleop --headless --task push-easy --env 5 --device spacemouse --duration 8 --takeover-at 3 --checkpoint '" +
                                        prior.string() + "' --out '" + demos.string() + "' --json",
                                    "env SPNAV_SOCKET='" + socket.string() + "'");
  daemon.Stop();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["takeover"]["at"].get<int>(), 3) << r.out;
  ASSERT_EQ(j["demos_saved"].get<int>(), 1) << r.out;  // the correction succeeded: it is kept

  const Dataset d = Dataset::Open(demos);
  ASSERT_EQ(d.demos().size(), 5u);
  EXPECT_FALSE(d.demos()[3].correction());
  ASSERT_TRUE(d.demos()[4].correction());
  EXPECT_EQ(d.demos()[4].takeover_step, 3);
  const DemoRecord c = d.Read("demo_4");
  EXPECT_TRUE(c.success);
  EXPECT_EQ(c.policy["kind"], "prior");
  EXPECT_EQ(c.policy["prior.pt"], HashHex(HashFile(prior / "prior.pt")));
  ASSERT_GT(c.num_samples(), 4);

  // The first 3 actions are the prior's own as rollout --policy prior runs
  // it (the latent it gives environment 5, the actions done in double
  // precision), decided here again, and stored as float32.
  {
    EglContext context;
    Renderer renderer;
    const PriorPolicy policy = PriorPolicy::Load(prior);
    const auto task = MakeTask("push-easy");
    auto env = task->Make(task->Sample(kDemoStream, 5), &renderer);
    const Eigen::VectorXd z = EpisodeLatent(kDemoStream, 5, policy.arch().latent_dim);
    for (int t = 0; t < 3; ++t) {
      const Eigen::VectorXd a = policy.Act(env->Observe(), z);
      EXPECT_EQ(c.actions[static_cast<std::size_t>(t)], Eigen::VectorXf(a.cast<float>())) << "decision " << t;
      env->Act(a);
    }
  }
  // After them, the device's: straight ahead (+x).
  for (int t = 3; t < c.num_samples(); ++t) {
    const auto& a = c.actions[static_cast<std::size_t>(t)];
    EXPECT_GT(a[0], 0.01f) << "decision " << t;
    EXPECT_NEAR(a[1], 0.0f, 1e-6f) << "decision " << t;
  }
  const auto v = test::RunPacstudio("dataset validate '" + demos.string() + "'");
  EXPECT_EQ(v.exit_code, 0) << v.err;
  const auto rep = test::RunPacstudio("dataset replay '" + demos.string() + "' --demo 4 --json");
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const auto rj = nlohmann::json::parse(rep.out);
  EXPECT_TRUE(rj[0]["replayed_success"].get<bool>());
  EXPECT_EQ(rj[0]["max_depth_difference_m"].get<double>(), 0.0);
  const auto info = test::RunPacstudio("dataset info '" + demos.string() + "' --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["corrections"].get<int>(), 1);

  // Retraining on demos plus the correction starts from the prior's weights:
  // with a learning rate of 0 the decoder is the prior's, action for action.
  const auto train = [&](const std::string& out, const std::string& more) {
    const auto t = test::RunPacstudio("train-prior --dataset '" + demos.string() + "' --from '" + prior.string() + "' --out '" +
                                      (dir / out).string() + "' --json " + more);
    EXPECT_EQ(t.exit_code, 0) << t.err;
    return t.exit_code == 0 ? nlohmann::json::parse(t.out) : nlohmann::json();
  };
  const auto sample = [&](const std::filesystem::path& ckpt) {
    return test::RunPacstudio("sample-prior --checkpoint '" + ckpt.string() + "' --env 2 --samples 3 --json").out;
  };
  train("still", "--epochs 1 --learning-rate 0");
  EXPECT_EQ(sample(dir / "still"), sample(prior));
  // The 3 demos it trained on and the correction train; the 1 it validated on validates.
  const auto a = train("a", "--epochs 2 --seed 7");
  EXPECT_EQ(a["train_demos"].get<int>(), 4);
  EXPECT_EQ(a["valid_demos"].get<int>(), 1);
  EXPECT_EQ(train("only", "--epochs 1 --corrections only")["train_demos"].get<int>(), 1);
  EXPECT_EQ(train("exclude", "--epochs 1 --corrections exclude")["train_demos"].get<int>(), 3);
  const auto meta = ReadJson(dir / "a" / "prior.json");
  EXPECT_EQ(meta["fine_tuned_from"]["prior.pt"], HashHex(HashFile(prior / "prior.pt")));
  EXPECT_NE(sample(dir / "a"), sample(prior));
  // The same seed gives the same weights.
  train("b", "--epochs 2 --seed 7");
  EXPECT_EQ(ReadJson(dir / "b" / "prior.json")["weights"]["prior.pt"], meta["weights"]["prior.pt"]);
  // A fine-tuned folder resumes only as it began.
  const auto again = test::RunPacstudio("train-prior --dataset '" + demos.string() + "' --out '" + (dir / "a").string() + "' --epochs 3");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("was fine-tuned from"), std::string::npos) << again.err;

  // Corrections made where the prior was not trained: the push-easy prior
  // fine-tunes on push-hard demos (the same networks) into a push-hard
  // prior that names where it came from; a grasp dataset is refused.
  const auto hard = dir / "hard.hdf5", grasp = dir / "grasp.hdf5";
  ASSERT_EQ(test::RunPacstudio("collect --task push-hard --expert --envs 0:1 --per-env 2 --out '" + hard.string() + "'").exit_code, 0);
  const auto h = test::RunPacstudio("train-prior --dataset '" + hard.string() + "' --from '" + prior.string() + "' --out '" +
                                    (dir / "hard").string() + "' --epochs 1");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  const auto hard_meta = ReadJson(dir / "hard" / "prior.json");
  EXPECT_EQ(hard_meta["arch"]["task"], "push-hard");
  EXPECT_EQ(hard_meta["fine_tuned_from"]["task"], "push-easy");
  ASSERT_EQ(test::RunPacstudio("collect --task grasp --expert --envs 0:1 --per-env 1 --out '" + grasp.string() + "'").exit_code, 0);
  const auto g = test::RunPacstudio("train-prior --dataset '" + grasp.string() + "' --from '" + prior.string() + "' --out '" +
                                    (dir / "grasp").string() + "' --epochs 1");
  EXPECT_EQ(g.exit_code, 1) << g.err;
  EXPECT_NE(g.err.find("is not of the grasp architecture"), std::string::npos) << g.err;
}

}  // namespace
}  // namespace pac
