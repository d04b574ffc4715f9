// Recording by hand through the studio's own task thread: jog the gripper to
// a grasp, execute it, save the episode (re-simulated with observations),
// discard, resume and skip as the recording workflow does.
#include "datasets/recording.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/render/gl_context.h"
#include "core/tasks/operator.h"
#include "core/tasks/task_runner.h"
#include "core/util/error.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

using Clock = std::chrono::steady_clock;

TaskSnapshot WaitIdle(TaskRunner& runner, double timeout_s = 20.0) {
  TaskSnapshot s;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    runner.Sync(s);
  } while ((s.busy || s.pending_intents > 0) && Clock::now() < deadline);
  return s;
}

// Steers the jogged gripper to `goal` (x, y, z, yaw) with a proportional twist, as a hand on the SpaceMouse would.
void JogTo(TaskRunner& runner, const Eigen::Vector4d& goal) {
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  TaskSnapshot s;
  while (Clock::now() < deadline) {
    runner.Sync(s);
    const Eigen::Vector4d err = goal - s.jog_action;
    if (err.head<3>().norm() < 5e-4 && std::abs(err[3]) < 5e-3) break;
    Twist t;
    t.linear = (3.0 * err.head<3>()).cwiseMax(-0.15).cwiseMin(0.15);
    t.angular.z() = std::clamp(3.0 * err[3], -0.8, 0.8);
    runner.SetTwist(t);
    std::this_thread::sleep_for(std::chrono::milliseconds(16));
  }
  runner.SetTwist({});
}

TEST(RecordingTest, AJoggedAndExecutedGraspIsRecordedAndSavedAsTheFileReplaysIt) {
  const auto task = MakeTask("grasp");
  TaskRunner runner(MakeTask("grasp"), 0, 2);
  runner.Post({TaskIntent::Type::kRecord});
  // Where the expert would grasp this mug; the hand jogs the gripper there, then presses the button.
  const auto env = task->Make(task->Sample(0, 2), nullptr);
  const Eigen::Vector4d goal = task->ExpertAction(*env, 0);
  JogTo(runner, goal);
  TaskSnapshot s;
  runner.Sync(s);
  EXPECT_TRUE(s.recording);
  EXPECT_LT((s.end_effector.translation() - goal.head<3>()).norm(), 0.01) << "the arm tracks the jogged setpoint";
  runner.Post({TaskIntent::Type::kExecute});
  s = WaitIdle(runner);
  EXPECT_TRUE(s.done);
  EXPECT_TRUE(s.success) << "the jogged grasp lifts the mug";
  const std::vector<HandEpisode> episodes = runner.TakeEpisodes();
  ASSERT_EQ(episodes.size(), 1u);
  ASSERT_EQ(episodes[0].actions.size(), 1u);
  EXPECT_LT((episodes[0].actions[0].cast<double>() - goal).norm(), 0.01);
  EXPECT_TRUE(runner.TakeEpisodes().empty()) << "an episode is handed out once";

  RecordingPlan plan;
  plan.task = "grasp";
  plan.env_begin = 2;
  plan.env_end = 4;
  plan.per_env = 2;
  plan.file = test::OutputDir("recording_grasp") / "grasp.hdf5";
  DemoRecorder rec(plan);
  EglContext context;
  Renderer renderer;
  ASSERT_EQ(rec.current_env(), 2);
  ASSERT_TRUE(rec.Save(*task, episodes[0], renderer));
  const DemoRecord stored = rec.dataset().Read("demo_0");
  EXPECT_TRUE(stored.success);
  EXPECT_EQ(stored.demo, -1);
  ASSERT_EQ(stored.depth.size(), 1u);  // the observation the grasp was chosen from
  EXPECT_EQ(stored.depth[0].width, 128);
  EXPECT_EQ(stored.actions[0], episodes[0].actions[0]);
  EXPECT_EQ(rec.kept_in(2), 1);
  EXPECT_EQ(rec.current_env(), 2) << "two demos per environment";
}

TEST(RecordingTest, DiscardResumeAndSkipKeepTheWorkflowsBookkeeping) {
  const auto task = MakeTask("push-easy");
  EglContext context;
  Renderer renderer;
  // Hand episodes: straight pushes of 16 actions (they succeed in environments 0 and 1).
  const auto push = [&](std::int64_t index) {
    HandEpisode e;
    e.spec = task->Sample(0, index);
    auto env = task->Make(e.spec, nullptr);
    while (!env->done()) {
      e.actions.push_back(Eigen::Vector2f(0.02f, 0.0f));
      env->Act(e.actions.back().cast<double>());
    }
    e.success = env->success();
    return e;
  };
  RecordingPlan plan;
  plan.task = "push-easy";
  plan.env_begin = 0;
  plan.env_end = 3;
  plan.per_env = 1;
  plan.file = test::OutputDir("recording_workflow") / "push.hdf5";
  {
    DemoRecorder rec(plan);
    EXPECT_EQ(rec.target(), 3);
    ASSERT_TRUE(rec.Save(*task, push(0), renderer));
    EXPECT_EQ(rec.current_env(), 1);
    ASSERT_TRUE(rec.Save(*task, push(1), renderer));
    EXPECT_EQ(rec.current_env(), 2);
    // Throw the last one away: environment 1 is to do again, the file holds demo_0 only.
    EXPECT_TRUE(rec.DiscardLast());
    EXPECT_EQ(rec.current_env(), 1);
    EXPECT_EQ(rec.dataset().demos().size(), 1u);
    EXPECT_EQ(ValidateDataset(plan.file).size(), 0u);
  }
  // Closed and reopened: the file is resumed where it stopped.
  plan.resume = true;
  DemoRecorder again(plan);
  EXPECT_EQ(again.kept(), 1);
  EXPECT_EQ(again.current_env(), 1);
  again.SkipEnvironment();
  EXPECT_EQ(again.current_env(), 2);
  EXPECT_FALSE(again.DiscardLast()) << "nothing written in this session";
  // Without resume an existing file is refused; another task's file is named.
  plan.resume = false;
  EXPECT_THROW(DemoRecorder{plan}, UsageError);
  plan.resume = true;
  plan.task = "nav";
  try {
    DemoRecorder wrong(plan);
    ADD_FAILURE() << "a push file was opened for nav";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("holds task 'push-easy'"), std::string::npos) << e.what();
  }
}

// The scripted expert's demos name its version, and a file of an older
// version of the expert is not added to: nav's expert changed (version 2,
// routes that keep their distance), so a nav file from before is refused on
// resume with its name and both versions, and left as it was.
TEST(RecordingTest, ExpertDemosNameTheExpertsVersionAndResumeRefusesAnOlderOnes) {
  const auto dir = test::OutputDir("recording_expert_version");
  const auto file = dir / "nav.hdf5", old_file = dir / "old_nav.hdf5";
  auto r = test::RunPacstudio("--gfx egl collect --expert --task nav --envs 0:1 --per-env 1 --out '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    const Dataset real = Dataset::Open(file);
    ASSERT_EQ(real.env_args().at("expert_version"), 2);
    nlohmann::json args = real.env_args();
    args.erase("expert_version");  // as the files of the first nav expert were
    Dataset old = Dataset::Create(old_file, args);
    old.Append(real.Read("demo_0"));
  }
  r = test::RunPacstudio("--gfx egl collect --expert --task nav --envs 0:2 --per-env 1 --resume --out '" + old_file.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("old_nav.hdf5: its demos were made by version 1 of the nav expert, this is version 2: record into a new file"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Dataset::Open(old_file).demos().size(), 1u) << "the file is left as it was";
  // The current version's file resumes.
  r = test::RunPacstudio("--gfx egl collect --expert --task nav --envs 0:2 --per-env 1 --resume --out '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Dataset::Open(file).demos().size(), 2u);
}

TEST(RecordingTest, OperatorDemosRecordTheirSourceValidateReplayAndResume) {
  const auto dir = test::OutputDir("recording_operator");
  const auto file = dir / "operator.hdf5";
  auto r = test::RunPacstudio("--gfx egl collect --operator --operator-seed 4 --task push-hard --envs 0:3 --out '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("of the person's time"), std::string::npos) << r.out;
  std::size_t kept = 0;
  {
    const Dataset d = Dataset::Open(file);
    const nlohmann::json& args = d.env_args();
    EXPECT_EQ(args.at("source"), "operator");
    EXPECT_EQ(args.at("operator").at("seed"), 4);
    EXPECT_EQ(args.at("operator").at("config"), OperatorConfig{}.ToJson()) << "every parameter is recorded";
    EXPECT_FALSE(args.contains("expert_version")) << "not the expert's demos";
    kept = d.demos().size();
    ASSERT_GE(kept, 2u);
    for (const auto& s : d.demos()) {
      EXPECT_TRUE(s.success);
      EXPECT_EQ(s.demo, 0);
      const DemoRecord rec = d.Read(s.name);
      EXPECT_EQ(rec.info.at("source"), "operator");
      EXPECT_GE(rec.info.at("operator").at("attempts").get<int>(), 1);
      EXPECT_GT(rec.info.at("operator").at("seconds").get<double>(), 0.2 * rec.num_samples());
    }
  }
  r = test::RunPacstudio("dataset validate '" + file.string() + "'", "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = test::RunPacstudio("--gfx egl dataset replay --json '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json replay = nlohmann::json::parse(r.out);
  ASSERT_EQ(replay.size(), kept);
  for (const auto& e : replay) {
    EXPECT_TRUE(e.at("replayed_success").get<bool>()) << e.dump();
    EXPECT_LT(e.at("max_depth_difference_m").get<double>(), 1e-5) << e.dump();
  }
  // robomimic's layout, read by h5py as any other demo.
  const auto py = dir / "check.py";
  std::ofstream(py) << "import h5py, json\n"
                       "f = h5py.File('" + file.string() + "', 'r')\n"
                       "d = f['data']\n"
                       "assert json.loads(d.attrs['env_args'])['source'] == 'operator'\n"
                       "g = d['demo_0']\n"
                       "n = int(g.attrs['num_samples'])\n"
                       "assert g['actions'].shape == (n, 2) and g['obs/depth'].shape == (n, 150, 150, 1)\n"
                       "assert g['dones'][-1] == 1\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + py.string()).c_str()), 0);
  // Resuming with another operator is refused and the file is kept; the same one adds only what is missing.
  const auto other = dir / "slow.json";
  std::ofstream(other) << R"({"speed_limit_mps": 0.03})";
  r = test::RunPacstudio("--gfx egl collect --operator --operator-seed 4 --operator-config '" + other.string() +
                         "' --task push-hard --envs 0:4 --resume --out '" + file.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file.string() + ": its operator demos were made with"), std::string::npos) << r.err;
  EXPECT_EQ(Dataset::Open(file).demos().size(), kept);
  r = test::RunPacstudio("--gfx egl collect --operator --operator-seed 4 --task push-hard --envs 0:3 --resume --out '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Dataset::Open(file).demos().size(), kept) << "nothing is recorded twice";
  // An expert's file is not topped up with an operator's demos.
  r = test::RunPacstudio("--gfx egl collect --expert --task push-hard --envs 0:4 --resume --out '" + file.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("holds demos of source 'operator'"), std::string::npos) << r.err;
  // Tasks without an operator model, and contradictory flags, are named.
  r = test::RunPacstudio("--gfx egl collect --operator --task grasp --envs 0:1 --out '" + (dir / "g.hdf5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the grasp task has no operator model"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "g.hdf5"));
  r = test::RunPacstudio("--gfx egl collect --operator --expert --task push-easy --envs 0:1 --out '" + (dir / "b.hdf5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("pass one"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pac
