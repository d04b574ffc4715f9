// The cVAE prior on real demonstrations (collected by the real binary): each
// task's model fits a tiny dataset, checkpoints reload to the same outputs,
// seeds fix the weights, a cancelled and resumed job ends where an
// uninterrupted one does, and bad inputs are named.
#include "core/learn/prior.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <tuple>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/tasks/grasp_task.h"
#include "core/tasks/tabletop_setup.h"
#include "datasets/hdf5_dataset.h"
#include "core/util/rng.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

std::filesystem::path Demos(const std::string& name, const std::string& args) {
  const auto file = test::OutputDir("prior_data_" + name) / (name + ".hdf5");
  const auto r = test::RunPacstudio("collect --expert --out '" + file.string() + "' " + args, "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return file;
}

// The first observation of a dataset's first demo, as the environment gives it.
Observation FirstObservation(const std::filesystem::path& file) {
  const DemoRecord r = Dataset::Open(file).Read("demo_0");
  Observation o;
  if (!r.depth.empty()) o.depth = r.depth[0];
  if (!r.rgb.empty()) o.rgb = r.rgb[0];
  if (!r.obs_state.empty()) o.state = r.obs_state[0].cast<double>();
  return o;
}

// The file's demos as training takes them, split by the config.
DemoSet Read(const std::filesystem::path& file, const PriorTrainingConfig& c) { return ReadDemoSet(file, c.seed, c.valid_fraction); }

PriorTrainingConfig Quick(int epochs, int batch_size = 8, double learning_rate = 1e-3) {
  PriorTrainingConfig c;
  c.epochs = epochs;
  c.kl_weight = 0.0;  // fitting the data is the point here
  c.batch_size = batch_size;
  c.learning_rate = learning_rate;
  // One thread: ctest runs two tests at once on two cores, and torch's two
  // threads meet at a barrier in every operation, so with one of them
  // waiting for a core the pair crawled (the nav fit, 68 s alone, took 298 s
  // beside a studio test).
  c.threads = 1;
  return c;
}

// The training loss (the encoder sees the action: with lambda = 0 nothing stops it) falls to a small share of where it began.
void ExpectFits(const std::string& task, const std::string& args, int epochs, int batch_size, double share) {
  const auto file = Demos(task, args);
  PriorTrainingConfig c = Quick(epochs, batch_size, 3e-3);
  c.rotate_augment = false;  // the same samples every epoch, so that they can be fitted
  PriorTrainer t(Read(file, c), test::OutputDir("prior_fit_" + task), c);
  while (!t.done()) t.RunEpoch();
  const double first = t.history().front().reconstruction, last = t.history().back().reconstruction;
  EXPECT_LT(last, share * first) << task << ": from " << first << " to " << last;
}

TEST(PriorTest, GraspModelFitsATinyDataset) { ExpectFits("grasp", "--task grasp --envs 0:2 --per-env 2", 100, 8, 0.1); }
TEST(PriorTest, PushModelFitsATinyDataset) { ExpectFits("push-easy", "--task push-easy --envs 0:1 --per-env 1", 150, 1, 0.1); }
TEST(PriorTest, NavModelFitsATinyDataset) { ExpectFits("nav", "--task nav --envs 0:1 --per-env 1", 50, 4, 0.1); }

TEST(PriorTest, CheckpointsReloadBitForBitAndSeedsFixTheWeights) {
  const auto file = Demos("grasp_ckpt", "--task grasp --envs 0:3 --per-env 2");
  const Observation o = FirstObservation(file);
  const Eigen::VectorXd z = Eigen::VectorXd::LinSpaced(10, -1.0, 1.0);
  const auto dir_a = test::OutputDir("prior_ckpt_a"), dir_b = test::OutputDir("prior_ckpt_b");
  Eigen::VectorXd in_memory;
  {
    PriorTrainer a(Read(file, Quick(3)), dir_a, Quick(3));
    while (!a.done()) a.RunEpoch();
    in_memory = a.policy().Act(o, z);
  }
  const Eigen::VectorXd loaded = PriorPolicy::Load(dir_a).Act(o, z);
  EXPECT_EQ(loaded, in_memory) << "reloaded: " << loaded.transpose() << "\nin memory: " << in_memory.transpose();
  PriorTrainer b(Read(file, Quick(3)), dir_b, Quick(3));
  while (!b.done()) b.RunEpoch();
  EXPECT_EQ(PriorPolicy::Load(dir_b).Act(o, z), loaded) << "the same seed, the same weights (the rotation augmentation's angles included)";
  PriorTrainingConfig other = Quick(3);
  other.seed = 7;
  PriorTrainer c(Read(file, other), test::OutputDir("prior_ckpt_c"), other);
  while (!c.done()) c.RunEpoch();
  EXPECT_NE(c.policy().Act(o, z), loaded) << "another seed, other weights";
  // The decoder depends on z: another latent, another grasp.
  EXPECT_NE(PriorPolicy::Load(dir_a).Act(o, -z), loaded);
}

TEST(PriorTest, CancelledAndResumedTrainingEndsWithTheUninterruptedWeights) {
  const auto file = Demos("push_resume", "--task push-easy --envs 0:2 --per-env 2");
  const Observation o = FirstObservation(file);
  const Eigen::VectorXd z = Eigen::VectorXd::Constant(5, 0.3);
  const auto whole = test::OutputDir("prior_resume_whole"), parts = test::OutputDir("prior_resume_parts");
  PriorTrainingConfig c = Quick(4);
  c.kl_weight = 0.05;         // the sampled latent's noise is part of what must repeat
  c.final_lr_fraction = 0.1;  // and the learning rate's schedule
  {
    PriorTrainer t(Read(file, c), whole, c);
    while (!t.done()) t.RunEpoch();
  }
  {
    PriorTrainer t(Read(file, c), parts, c);
    t.RunEpoch();
    t.RunEpoch();
    std::atomic<bool> cancel{true};
    EXPECT_FALSE(t.RunEpoch(&cancel)) << "a cancelled epoch is not finished";
    EXPECT_EQ(t.epoch(), 2);
  }  // the process "ends" here
  PriorTrainer resumed(Read(file, c), parts, c);
  EXPECT_EQ(resumed.epoch(), 2);
  EXPECT_EQ(resumed.history().size(), 2u);
  while (!resumed.done()) resumed.RunEpoch();
  EXPECT_EQ(PriorPolicy::Load(parts).Act(o, z), PriorPolicy::Load(whole).Act(o, z));
}

// Training takes its demos in memory: a set made by hand (no file behind it)
// trains on exactly its split, its checkpoint records the source it was
// given, and a resume on a set of another source is refused.
TEST(PriorTest, TrainsOnDemosInMemoryAndRecordsTheirSource) {
  const auto file = Demos("grasp_memory", "--task grasp --envs 0:2 --per-env 2");
  const Dataset data = Dataset::Open(file);
  ASSERT_EQ(data.demos().size(), 4u);
  DemoSet set;
  set.name = "four grasps in memory";
  set.env_args = data.env_args();
  for (const auto& d : data.demos()) (set.train.size() < 3 ? set.train : set.valid).push_back(data.Read(d.name));
  set.source = {{"hash", "made-by-hand-1"}, {"demos", 4}};
  const auto dir = test::OutputDir("prior_memory");
  {
    PriorTrainer t(set, dir, Quick(1));
    EXPECT_EQ(t.arch().task, "grasp");
    std::size_t train = 0;
    for (const auto& d : set.train) train += static_cast<std::size_t>(d.num_samples());
    EXPECT_EQ(t.train_samples(), train);
    EXPECT_EQ(t.valid_samples(), static_cast<std::size_t>(set.valid[0].num_samples()));
    ASSERT_TRUE(t.RunEpoch());
  }
  nlohmann::json meta;
  std::ifstream(dir / "prior.json") >> meta;
  EXPECT_EQ(meta.at("dataset").at("hash"), "made-by-hand-1");
  EXPECT_EQ(meta.at("dataset").at("task"), "grasp");
  DemoSet other = set;
  other.source["hash"] = "made-by-hand-2";
  EXPECT_THROW(PriorTrainer resumed(other, dir, Quick(2)), UsageError) << "a resume on another set of demos";
  set.train.clear();
  set.valid.clear();
  try {
    PriorTrainer t(set, test::OutputDir("prior_memory_empty"), Quick(1));
    ADD_FAILURE() << "an empty set trained";
  } catch (const PriorError& e) {
    EXPECT_NE(std::string(e.what()).find("four grasps in memory has no demos"), std::string::npos) << e.what();
  }
}

// A kill between the three files of one checkpoint: the commit the next run
// finishes (prior.json.next was whole), and a prior.pt that is not the one
// prior.json names, which a resume refuses instead of training another model.
TEST(PriorTest, ACheckpointCutBetweenItsFilesIsFinishedOrRefused) {
  const auto file = Demos("push_torn", "--task push-easy --envs 0:2 --per-env 1");
  const auto two = test::OutputDir("prior_torn_two"), three = test::OutputDir("prior_torn_three"), four = test::OutputDir("prior_torn_four");
  const PriorTrainingConfig c = Quick(4);
  const auto train = [&](const std::filesystem::path& dir, int epochs) {
    PriorTrainer t(Read(file, c), dir, c);
    while (t.epoch() < epochs) t.RunEpoch();
  };
  train(two, 2);
  train(three, 3);
  train(four, 4);
  for (const auto& d : {two, three, four}) {
    for (const char* f : {"prior.pt.next", "optimizer.pt.next", "prior.json.next"}) EXPECT_FALSE(std::filesystem::exists(d / f)) << f;
  }
  // Epoch 3's commit into `two`, killed after its first rename: prior.pt is epoch 3's, prior.json still epoch 2's.
  const auto cut = test::OutputDir("prior_torn_cut");
  std::filesystem::copy(two, cut);
  std::filesystem::copy_file(three / "prior.pt", cut / "prior.pt", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(three / "optimizer.pt", cut / "optimizer.pt.next");
  std::filesystem::copy_file(three / "prior.json", cut / "prior.json.next");
  // A reader does not load weights prior.json does not name.
  EXPECT_THROW(PriorPolicy::Load(cut), PriorError);
  {
    PriorTrainer resumed(Read(file, c), cut, c);
    EXPECT_EQ(resumed.epoch(), 3) << "the cut commit was not finished";
    while (!resumed.done()) resumed.RunEpoch();
  }
  EXPECT_EQ(HashFile(cut / "prior.pt"), HashFile(four / "prior.pt")) << "not the uninterrupted run's weights";
  // A prior.pt replaced by another epoch's, with no commit to finish: refused, named.
  const auto swapped = test::OutputDir("prior_torn_swapped");
  std::filesystem::copy(two, swapped);
  std::filesystem::copy_file(three / "prior.pt", swapped / "prior.pt", std::filesystem::copy_options::overwrite_existing);
  try {
    PriorTrainer t(Read(file, c), swapped, c);
    ADD_FAILURE() << "a resume from weights prior.json does not name";
  } catch (const PriorError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the file prior.json names"), std::string::npos) << e.what();
  }
  // A kill before prior.json.next was whole: the old checkpoint stands, the stray files go.
  const auto early = test::OutputDir("prior_torn_early");
  std::filesystem::copy(two, early);
  std::filesystem::copy_file(three / "prior.pt", early / "prior.pt.next");
  {
    PriorTrainer t(Read(file, c), early, c);
    EXPECT_EQ(t.epoch(), 2);
  }
  EXPECT_FALSE(std::filesystem::exists(early / "prior.pt.next"));
}

TEST(PriorTest, BadInputsAreNamed) {
  // An empty dataset.
  const auto dir = test::OutputDir("prior_bad");
  Dataset::Create(dir / "empty.hdf5", {{"task", "grasp"}});
  auto r = test::RunPacstudio("train-prior --task grasp --dataset '" + (dir / "empty.hdf5").string() + "' --out '" + (dir / "p").string() + "'");
  EXPECT_EQ(r.exit_code, 1);  // an input file refused
  EXPECT_NE(r.err.find("empty.hdf5 has no demos"), std::string::npos) << r.err;
  // A dataset of another task.
  const auto push = Demos("push_bad", "--task push-easy --envs 0:1 --per-env 1");
  r = test::RunPacstudio("train-prior --task grasp --dataset '" + push.string() + "' --out '" + (dir / "p").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("push_bad.hdf5 holds push-easy demos, not grasp"), std::string::npos) << r.err;
  // A checkpoint of another architecture, by its JSON and by its weights.
  r = test::RunPacstudio("train-prior --dataset '" + push.string() + "' --out '" + (dir / "push_prior").string() + "' --epochs 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + (dir / "push_prior").string() + "' --envs 0:1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a push-easy prior cannot run on grasp"), std::string::npos) << r.err;
  const auto grasp = Demos("grasp_bad", "--task grasp --envs 0:1 --per-env 1");
  r = test::RunPacstudio("train-prior --dataset '" + grasp.string() + "' --out '" + (dir / "grasp_prior").string() + "' --epochs 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::filesystem::copy_file(dir / "grasp_prior" / "prior.pt", dir / "push_prior" / "prior.pt", std::filesystem::copy_options::overwrite_existing);
  try {
    PriorPolicy::Load(dir / "push_prior");
    ADD_FAILURE() << "grasp weights loaded as a push prior";
  } catch (const PriorError& e) {
    EXPECT_NE(std::string(e.what()).find("push_prior/prior.pt"), std::string::npos) << e.what();
  }
  // Training on into a folder of another dataset is refused rather than mixed.
  r = test::RunPacstudio("train-prior --dataset '" + push.string() + "' --out '" + (dir / "grasp_prior").string() + "' --epochs 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("another architecture"), std::string::npos) << r.err;
  // An architecture whose action widths are not its task's coding (the
  // decoder's output would be read past its end), or whose loss is not its
  // kind: refused with the field named.
  for (const auto& [key, value, message] : {std::tuple<const char*, nlohmann::json, std::string>{
                                                "net_action_dim", 3, "arch.action_dim 4 and net_action_dim 3 are not the grasp task's 4 and 5"},
                                            {"loss", "cross-entropy", "arch.loss 'cross-entropy' is not of the form l1+<w>l2"}}) {
    const auto bad = dir / (std::string("grasp_prior_bad_") + key);
    std::filesystem::create_directories(bad);
    for (const char* f : {"prior.json", "prior.pt"}) std::filesystem::copy_file(dir / "grasp_prior" / f, bad / f, std::filesystem::copy_options::overwrite_existing);
    nlohmann::json m;
    std::ifstream(bad / "prior.json") >> m;
    m.at("arch")[key] = value;
    std::ofstream(bad / "prior.json") << m.dump();
    r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + bad.string() + "' --envs 0:1");
    EXPECT_EQ(r.exit_code, 1) << key;  // an input file refused
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(bad.filename().string()), std::string::npos) << r.err;
  }
  // The demonstrations' own stream is not an evaluation.
  r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + (dir / "grasp_prior").string() + "' --envs 0:1 --seed 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the stream the prior's demonstrations came from"), std::string::npos) << r.err;
  // Demos seen through another camera than the task's: a file from before
  // datasets named theirs saw grasp through the first one, 90 degrees.
  {
    const Dataset real = Dataset::Open(grasp);
    nlohmann::json args = real.env_args();
    ASSERT_EQ(args.at("observation_camera").at("fov_y_deg").get<double>(), 45.0);
    args.erase("observation_camera");
    Dataset old = Dataset::Create(dir / "old_camera.hdf5", args);
    old.Append(real.Read("demo_0"));
  }
  const std::string old_camera = "its demos were seen through a camera of 128 x 128 px, 90 degrees; the grasp task's has 128 x 128 px, 45 degrees";
  r = test::RunPacstudio("train-prior --dataset '" + (dir / "old_camera.hdf5").string() + "' --out '" + (dir / "p_old").string() + "'");
  EXPECT_EQ(r.exit_code, 1);  // an input file refused
  EXPECT_NE(r.err.find("old_camera.hdf5: " + old_camera + ": record them again"), std::string::npos) << r.err;
  r = test::RunPacstudio("collect --expert --task grasp --envs 0:2 --per-env 1 --resume --out '" + (dir / "old_camera.hdf5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("old_camera.hdf5: " + old_camera + ": record into a new file"), std::string::npos) << r.err;
  EXPECT_EQ(Dataset::Open(dir / "old_camera.hdf5").demos().size(), 1u) << "the file is left as it was";
  // A prior of such demos (from before priors named the camera).
  nlohmann::json meta;
  std::ifstream(dir / "grasp_prior" / "prior.json") >> meta;
  meta.at("dataset").erase("observation_camera");
  std::ofstream(dir / "grasp_prior" / "prior.json") << meta.dump();
  r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + (dir / "grasp_prior").string() + "' --envs 0:1");
  EXPECT_EQ(r.exit_code, 1);  // an input file refused
  EXPECT_NE(r.err.find("grasp_prior/prior.json: " + old_camera + ": train it again on demos recorded now"), std::string::npos) << r.err;
}

// Of the pixels where either depth image shows the mug (nearer than the table
// at 0.7 m), the share where they differ by more than 5 mm.
double MugMismatch(const DepthImage& a, const DepthImage& b) {
  int mug = 0, bad = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    if (a.data[i] > 0.695f && b.data[i] > 0.695f) continue;
    ++mug;
    bad += std::abs(a.data[i] - b.data[i]) > 0.005f;
  }
  return mug > 0 ? static_cast<double>(bad) / mug : 1.0;
}

// The augmentation training applies to grasp samples is what the real scene
// gives: the mug turned about the camera's axis, rendered, and the expert's
// grasp of it.
TEST(PriorTest, GraspRotationAugmentationIsTheSceneTurned) {
  EglContext context;
  Renderer renderer;
  GraspTask task;
  const EnvSpec spec = task.Sample(2, 7);
  auto env = task.Make(spec, &renderer);
  const DepthImage depth = env->Observe().depth;
  const Eigen::VectorXd grasp = task.ExpertAction(*env, 1);
  for (const double theta : {0.9, -2.4}) {
    EnvSpec turned = spec;
    const double x = turned.params["pose"][0].get<double>() - kTaskCameraAxisX, y = turned.params["pose"][1].get<double>() - kTaskCameraAxisY;
    turned.params["pose"] = {kTaskCameraAxisX + std::cos(theta) * x - std::sin(theta) * y, kTaskCameraAxisY + std::sin(theta) * x + std::cos(theta) * y,
                             turned.params["pose"][2].get<double>() + theta};
    auto env2 = task.Make(turned, &renderer);
    const DepthImage seen = env2->Observe().depth;
    const Eigen::VectorXd expert = task.ExpertAction(*env2, 1);
    DepthImage d = depth, wrong = depth;
    Eigen::VectorXd a = grasp, a_wrong = grasp;
    RotateGraspExample(d, a, theta);
    RotateGraspExample(wrong, a_wrong, -theta);
    // Only edges may differ (interpolation across the rim, its walls 1 or 2
    // pixels wide): a quarter of the mug's pixels here, three quarters for a wrong turn.
    EXPECT_LT(MugMismatch(d, seen), 0.3) << "theta " << theta;
    EXPECT_GT(MugMismatch(wrong, seen), 0.6) << "theta " << theta << ": the test tells a wrong turn apart";
    EXPECT_NEAR(a[0], expert[0], 1e-6) << theta;
    EXPECT_NEAR(a[1], expert[1], 1e-6) << theta;
    EXPECT_NEAR(a[2], expert[2], 1e-6) << theta;
    EXPECT_NEAR(std::remainder(a[3] - expert[3], std::numbers::pi), 0.0, 1e-6) << theta << ": the gripper is the same under a half turn";
  }
}

TEST(PriorTest, RolloutWithThePriorSamplesOneLatentPerEpisodeOnTheValidationStream) {
  const auto file = Demos("grasp_rollout", "--task grasp --envs 0:2 --per-env 1");
  const auto dir = test::OutputDir("prior_rollout");
  ASSERT_EQ(test::RunPacstudio("train-prior --dataset '" + file.string() + "' --out '" + dir.string() + "' --epochs 2").exit_code, 0);
  const auto r = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + dir.string() + "' --envs 0:3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["seed"], 3);  // the validation stream, where settings are chosen
  EXPECT_EQ(j["episodes"], 3);
  ASSERT_EQ(j["per_episode"].size(), 3u);
  EXPECT_EQ(j["per_episode"][0]["z"].size(), 10u);
  EXPECT_NE(j["per_episode"][0]["z"], j["per_episode"][1]["z"]);
  // Seeded: the same command, the same latents and outcomes.
  const auto again = nlohmann::json::parse(test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + dir.string() + "' --envs 0:3 --json").out);
  EXPECT_EQ(again["per_episode"], j["per_episode"]);
}

// The decoder's answer for one observation and latent does not depend on the
// batch it is decoded in (its size, its other members, its place there), bit
// for bit: what lets rollouts be batched without changing their outcomes.
TEST(PriorTest, BatchedDecodingEqualsOneAtATimeBitForBit) {
  EglContext context;
  Renderer renderer;
  for (const std::string task_name : {"grasp", "push-easy", "nav"}) {
    const auto dir = test::OutputDir("prior_batched_" + task_name);
    std::string error;
    ASSERT_FALSE(test::TrainSmallPrior(dir, task_name, 1, &error).empty()) << error;
    const PriorPolicy prior = PriorPolicy::Load(dir / "prior");
    const auto task = MakeTask(task_name);
    std::vector<Observation> obs;
    for (int e = 0; e < 5; ++e) obs.push_back(task->Make(task->Sample(kValidStream, e), &renderer)->Observe());
    const int dim = prior.arch().latent_dim;
    std::vector<Eigen::VectorXd> alone;
    std::vector<const Observation*> all_obs;
    std::vector<Eigen::VectorXd> all_z;
    for (int k = 0; k < 16; ++k) {
      all_obs.push_back(&obs[static_cast<std::size_t>(k * 3 % 5)]);
      all_z.push_back(EpisodeLatent(11, k, dim));
      alone.push_back(prior.Act(*all_obs.back(), all_z.back()));
    }
    for (const int threads : {1, 2}) {
    SetTorchThreads(threads);  // the rollout workers run torch on one thread each
    for (const std::size_t b : {2u, 3u, 7u, 16u}) {
      for (std::size_t first = 0; first + b <= 16; first += b) {
        const std::vector<const Observation*> o(all_obs.begin() + static_cast<std::ptrdiff_t>(first), all_obs.begin() + static_cast<std::ptrdiff_t>(first + b));
        const std::vector<Eigen::VectorXd> z(all_z.begin() + static_cast<std::ptrdiff_t>(first), all_z.begin() + static_cast<std::ptrdiff_t>(first + b));
        const auto batched = prior.ActBatch(o, z);
        for (std::size_t k = 0; k < b; ++k) {
          EXPECT_EQ(batched[k], alone[first + k]) << task_name << ": " << threads << " threads, batch " << b << ", member " << k
                                                  << ": largest difference " << (batched[k] - alone[first + k]).cwiseAbs().maxCoeff();
        }
      }
    }
    }
  }
}

}  // namespace
}  // namespace pac
