// The studio as a user starts it: the real binary in a real window under Xvfb.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/hdf5_dataset.h"
#include "tests/support/fake_spacenavd.h"
#include "tests/support/kill.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

struct PixelCounts {
  int cube = 0;       // saturated red: the cube
  int table = 0;      // brown: the table top
  int title_bar = 0;  // ImGui's dark-style active/inactive title bar blues
  int depth_map = 0;  // the colour map's yellow-green (near) in the Camera panel
};

PixelCounts Count(const cv::Mat& bgr, cv::Rect roi) {
  PixelCounts c;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int b = p[0], g = p[1], r = p[2];
      if (r > 150 && g < 90 && b < 80) ++c.cube;
      if (r > 120 && r < 230 && g > 80 && g < 170 && b > 50 && b < 120 && r - g > 20 && g - b > 15) ++c.table;
      if (b > 90 && b < 140 && g > 40 && g < 80 && r > 20 && r < 55) ++c.title_bar;
      if (r > 150 && g > 180 && b < 80) ++c.depth_map;
    }
  }
  return c;
}

// Pixels of the viewport (right of the Simulation panel, left of the Camera
// panel, above the Log) within 8 of an exact colour: what the overlays draw.
int CountViewportColour(const cv::Mat& bgr, int red, int green, int blue) {
  int n = 0;
  for (int y = 0; y < bgr.rows - 190; ++y) {
    for (int x = 300; x < bgr.cols - 330; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - red) < 8 && std::abs(p[1] - green) < 8 && std::abs(p[0] - blue) < 8) ++n;
    }
  }
  return n;
}

void CheckScreenshot(const std::string& path, int w, int h) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << path;
  ASSERT_EQ(img.cols, w);
  ASSERT_EQ(img.rows, h);
  // The layout: Simulation 250 px on the left, Camera 330 px on the right, Log
  // 160 px and the status bar 26 px at the bottom, the viewport in between.
  const int top_h = h - 160 - 26;
  const cv::Rect viewport(250, 20, w - 580, top_h - 20);
  const cv::Rect camera(w - 330, 0, 330, top_h);
  const PixelCounts v = Count(img, viewport);
  EXPECT_GT(v.table, viewport.area() / 20) << "the viewport does not show the table";
  EXPECT_GT(v.cube, 20) << "the viewport does not show the cube";
  const PixelCounts cam = Count(img, camera);
  EXPECT_GT(cam.table, 150 * 150 / 2) << "the Camera panel does not show the task camera's RGB";
  EXPECT_GT(cam.cube, 10) << "the Camera panel's RGB does not show the cube";
  EXPECT_GT(cam.depth_map, 10) << "the Camera panel's depth does not show the cube nearer than the table";
  // Title bars of the panels, across the top and above the Log.
  const PixelCounts titles = Count(img, cv::Rect(0, 0, w, 20));
  EXPECT_GT(titles.title_bar, w / 2) << "no panel title bars";
  const PixelCounts log_title = Count(img, cv::Rect(0, top_h, w, 20));
  EXPECT_GT(log_title.title_bar, w / 2) << "no Log panel";
}

TEST(StudioTest, StartsRendersThePanelsAndExits) {
  const auto dir = test::OutputDir("studio");
  const std::string shot = (dir / "studio.png").string();
  const auto r = test::RunPacstudio("gui --frames 40 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CheckScreenshot(shot, 1280, 800);
  EXPECT_NE(r.err.find("screenshot saved"), std::string::npos);
}

TEST(StudioTest, OffscreenStudioDrawsTheSameLayoutWithoutADisplay) {
  const auto dir = test::OutputDir("studio_egl");
  const std::string shot = (dir / "studio.png").string();
  const auto r = test::RunPacstudio("--gfx egl gui --frames 10 --width 1100 --height 700 --screenshot '" + shot + "'",
                                    "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CheckScreenshot(shot, 1100, 700);
}

TEST(StudioTest, TaskModeRunsTheGraspExpertLive) {
  const auto dir = test::OutputDir("studio_task");
  const std::string shot = (dir / "studio.png").string();
  // 200 frames at about 50 per second outlast the 3.1 s grasp played in real time.
  const auto r = test::RunPacstudio("gui --task grasp --env 4 --run-expert 1 --frames 200 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("grasp expert, demo 1: success"), std::string::npos) << r.err;
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // The mug is blue (0.25, 0.55, 0.85): in the viewport and in the Camera panel.
  auto blue = [&](cv::Rect roi) {
    int n = 0;
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        if (p[0] > 120 && p[0] > p[2] + 60 && p[1] > 60) ++n;
      }
    }
    return n;
  };
  EXPECT_GT(blue(cv::Rect(250, 20, 700, 590)), 50) << "no mug in the viewport";
  EXPECT_GT(blue(cv::Rect(950, 40, 330, 270)), 20) << "no mug in the Camera panel";
}

TEST(StudioTest, NavModeShowsTheRobotsViewAndTheMapWithTheTrajectory) {
  const auto dir = test::OutputDir("studio_nav");
  const std::string shot = (dir / "studio.png").string();
  // Environment 3's right-hand route takes 31 primitives, 7.75 s at 0.25 s each.
  const auto r = test::RunPacstudio("gui --task nav --env 3 --run-expert 1 --frames 700 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("nav expert, demo 1: success"), std::string::npos) << r.err;
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  auto count = [&](cv::Rect roi, auto pred) {
    int n = 0;
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      for (int x = roi.x; x < roi.x + roi.width; ++x) n += pred(img.at<cv::Vec3b>(y, x)) ? 1 : 0;
    }
    return n;
  };
  // The map (lower right): the driven trajectory in blue (30, 90, 200) and the target region (240, 170, 160).
  const cv::Rect map(950, 260, 330, 300);
  EXPECT_GT(count(map, [](cv::Vec3b p) { return p[0] > 170 && p[1] < 120 && p[2] < 60; }), 150) << "no trajectory on the map";
  EXPECT_GT(count(map, [](cv::Vec3b p) { return p[2] > 220 && p[1] > 150 && p[1] < 190 && p[0] > 140 && p[0] < 180; }), 1000)
      << "no target region on the map";
  // The red target box in the viewport, and in the robot's RGB image at the end of the route (it looks at it).
  const auto red = [](cv::Vec3b p) { return p[2] > 90 && p[2] > 3 * p[1] && p[2] > 3 * p[0]; };
  EXPECT_GT(count(cv::Rect(250, 20, 700, 590), red), 200) << "no red box in the viewport";
  EXPECT_GT(count(cv::Rect(950, 60, 165, 165), red), 200) << "no red box in the robot's view";
}

// The recording workflow as a user meets it: a SpaceMouse (a fake spacenavd
// speaking libspnav's protocol) pushes boxes in the studio while it records;
// the studio is closed, reopened on the same file and resumes; a demo replays.
TEST(StudioTest, SpaceMouseRecordsPushDemosAndAReopenedStudioResumesAndReplaysThem) {
  const auto dir = test::OutputDir("studio_record");
  const auto file = dir / "push.hdf5";
  // The puck is held pushed away from the user until the studio has recorded
  // every environment of the range (however long that takes on this machine).
  const auto record = [&](const std::string& envs) {
    const auto socket = test::FakeSpacenavd::SocketPath("studio_record");
    test::FakeSpacenavd daemon(socket);
    daemon.AddMotion(1.0, 900.0, {0, 0, -350, 0, 0, 0});
    daemon.Start();
    const auto r = test::RunPacstudio("gui --task push-easy --record '" + file.string() + "' --record-envs " + envs +
                                          " --per-env 1 --start-recording --quit-when-logged 'recording: every environment has its' --quit-after 900",
                                      "env SPNAV_SOCKET='" + socket.string() + "'");
    daemon.Stop();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("SpaceMouse: spacenavd at"), std::string::npos) << r.err;
    return r;
  };
  record("0:2");
  {
    const Dataset d = Dataset::Open(file);
    ASSERT_EQ(d.demos().size(), 2u);
    for (const auto& s : d.demos()) {
      const DemoRecord r = d.Read(s.name);
      EXPECT_TRUE(r.success) << s.name;
      EXPECT_EQ(r.demo, -1);
      EXPECT_EQ(r.env.index, s.name == "demo_0" ? 0 : 1);
      // Full deflection forward: the largest step straight ahead (+x) at every 5 Hz decision.
      for (const auto& a : r.actions) {
        EXPECT_FLOAT_EQ(a[0], 0.02f);
        EXPECT_EQ(a[1], 0.0f);
      }
    }
  }
  // Reopened on the same file with one more environment: only that one is recorded.
  const auto again = record("0:3");
  EXPECT_NE(again.err.find("resuming: 2 demos there"), std::string::npos) << again.err;
  const Dataset d = Dataset::Open(file);
  ASSERT_EQ(d.demos().size(), 3u);
  EXPECT_EQ(d.demos()[2].env.index, 2);
  EXPECT_TRUE(ValidateDataset(file).empty());
  // Browse and replay: the panel lists the file and re-simulates demo 2 beside its stored observations.
  const auto shot = (dir / "replay.png").string();
  const auto r = test::RunPacstudio("gui --task push-easy --dataset '" + file.string() + "' --replay 2 --quit-when-logged 'replay: step' --quit-after 600 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("replaying demo_2 of"), std::string::npos) << r.err;
  const cv::Mat img = cv::imread(shot);
  ASSERT_FALSE(img.empty());
  // The Camera panel's lower part holds the stored and the drawn depth images (the colour map's near yellow).
  const int w = img.cols;
  EXPECT_GT(Count(img, cv::Rect(w - 330, img.rows / 2, 330, img.rows / 2 - 190)).depth_map, 400);
}

// Counts the lines of `text` that match `re`.
int CountMatches(const std::string& text, const std::string& re) {
  const std::regex r(re);
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), r), std::sregex_iterator()));
}

// The idle frames of the studio's second --stats-every line ("N of M frames idle").
std::pair<long long, long long> SecondPeriodsIdleFrames(const std::string& log) {
  const std::regex r("frames/s over the last [0-9]+ s, resident memory [0-9.]+ MB, ([0-9]+) of ([0-9]+) frames idle");
  std::vector<std::pair<long long, long long>> periods;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), r); it != std::sregex_iterator(); ++it) {
    periods.emplace_back(std::stoll((*it)[1].str()), std::stoll((*it)[2].str()));
  }
  return periods.size() >= 2 ? periods[1] : std::make_pair(-1LL, -1LL);
}

// A window showing a scene at rest waits for input between frames instead
// of drawing the same picture 60 times a second; one a device drives (the
// key script, read each frame) never waits. Counted, not timed: the idle
// frames are those the loop let wait, whatever the machine's speed.
TEST(StudioTest, AnIdleWindowWaitsForInputAndADrivenOneDoesNot) {
  const auto dir = test::OutputDir("studio_idle");
  const auto keys = dir / "keys.txt";
  std::ofstream(keys) << "# push forward all the time\n0 100000 w\n";
  const std::string stats = "gui --task push-easy --stats-every 4 --quit-when-logged 'frames idle' 'frames idle' --quit-after 300";
  const auto idle = test::RunPacstudio(stats);
  ASSERT_EQ(idle.exit_code, 0) << idle.err;
  const auto [idle_frames, frames] = SecondPeriodsIdleFrames(idle.err);
  ASSERT_GT(frames, 0) << idle.err;
  // How many wait depends on how long a frame takes (each change of what is
  // shown, such as the status bar's frame rate once a second, draws a few at
  // full rate first); at 60 frames a second and none waiting it would be 0.
  EXPECT_GT(idle_frames, 0) << "a studio at rest drew every frame without waiting:\n" << idle.err;
  const auto driven = test::RunPacstudio(stats + " --keys '" + keys.string() + "'");
  ASSERT_EQ(driven.exit_code, 0) << driven.err;
  const auto [driven_idle, driven_frames] = SecondPeriodsIdleFrames(driven.err);
  ASSERT_GT(driven_frames, 0) << driven.err;
  EXPECT_EQ(driven_idle, 0) << "frames waited while the keys drove the gripper:\n" << driven.err;
}

// Kill -9 while the studio records demos (the key script pushes), trains the
// prior and fine-tunes a posterior at once; then a kill injected between the
// renames of a prior checkpoint the studio commits. After each, every demo it
// reported saved is in a dataset that validates, the checkpoint and the
// posterior hold the epochs reported, and a reopened studio resumes all three.
TEST(StudioTest, AStudioKilledWhileItRecordsTrainsAndFineTunesLosesNothingItSaved) {
  const auto dir = test::OutputDir("studio_kill");
  std::string error;
  const auto prior = test::TrainSmallPrior(dir, "push-easy", 1, &error);
  ASSERT_FALSE(prior.empty()) << error;
  const auto demos = dir / "demos.hdf5", hand = dir / "hand.hdf5", post = dir / "posterior", keys = dir / "keys.txt";
  std::ofstream(keys) << "# push forward all the time\n0 100000 w\n";
  const std::vector<std::string> args{"gui", "--task", "push-easy", "--keys", keys.string(), "--record", hand.string(), "--record-envs", "0:1000",
                                      "--per-env", "1", "--keep-failed", "--start-recording", "--dataset", demos.string(),
                                      "--train-prior", prior.string(), "--prior-epochs", "100000", "--quit-after", "1800"};
  auto with_posterior = args;
  for (const std::string& a : std::vector<std::string>{"--fine-tune", post.string(), "--nes-envs", "4", "--nes-epochs", "100000"}) with_posterior.push_back(a);
  const auto log = dir / "studio.log";
  // Killed once it has saved two demos, two prior epochs and a posterior epoch, whatever is in flight.
  ASSERT_TRUE(test::KillWhen(with_posterior, log, [&] {
    const std::string t = test::SlurpFile(log);
    return CountMatches(t, "recording: environment [0-9]+: .*saved") >= 2 && CountMatches(t, "prior: epoch [0-9]+ of 100000 saved") >= 2 &&
           CountMatches(t, "posterior: epoch [0-9]+ of 100000 saved") >= 1;
  }, std::chrono::seconds(1200))) << test::SlurpFile(log);
  const std::string first = test::SlurpFile(log);
  const int saved = CountMatches(first, "recording: environment [0-9]+: .*saved");
  EXPECT_EQ(ValidateDataset(hand), std::vector<std::string>{});
  const Dataset d = Dataset::Open(hand);
  EXPECT_GE(static_cast<int>(d.demos().size()), saved);  // one more if a demo was saved between the last line read and the kill
  EXPECT_LE(static_cast<int>(d.demos().size()), saved + 1);
  EXPECT_GE(test::ReadJson(prior / "prior.json")["epochs_done"].get<int>(), CountMatches(first, "prior: epoch [0-9]+ of 100000 saved"));
  EXPECT_GE(test::ReadJson(post / "posterior.json")["history"].size(), 1u);

  // Reopened with the fault: killed as the studio's third checkpoint is between its renames.
  ASSERT_TRUE(test::KilledAt(args, log, "prior/prior\\.json$#3")) << test::SlurpFile(log);
  EXPECT_TRUE(std::filesystem::exists(prior / "prior.json.next"));
  // Reopened again: the recording resumes on the demos there, the checkpoint's commit is finished, training goes on.
  const auto before = Dataset::Open(hand).demos().size();
  auto again = args;
  again.back() = "600";
  // Both repeat: an epoch saved, then a demo saved after it (the commit's repair and the recording's resume come before either).
  for (const char* re : {"prior: epoch [0-9]+ of 100000 saved", "recording: environment [0-9]+: .*saved"}) {
    again.push_back("--quit-when-logged");
    again.push_back(re);
  }
  std::ofstream(log, std::ios::app) << "=== reopened\n";
  const pid_t pid = test::Spawn(again, log);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string all = test::SlurpFile(log), reopened = all.substr(all.rfind("=== reopened"));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << reopened;
  EXPECT_NE(reopened.find("resuming: " + std::to_string(before) + " demos there"), std::string::npos) << reopened;
  EXPECT_NE(reopened.find("its commit is finished now"), std::string::npos) << reopened;
  EXPECT_NE(reopened.find("prior: resuming " + prior.string() + " after epoch"), std::string::npos) << reopened;
  EXPECT_EQ(CountMatches(reopened, "\\] error "), 0) << reopened;
  EXPECT_EQ(ValidateDataset(hand), std::vector<std::string>{});
  EXPECT_GT(Dataset::Open(hand).demos().size(), before);
  EXPECT_FALSE(std::filesystem::exists(prior / "prior.json.next"));
}

// The latent explorer draws the decoder's grasp (magenta) on the mug in the viewport.
TEST(StudioTest, LatentExplorerDrawsTheDecodedGraspOnTheMug) {
  const auto dir = test::OutputDir("studio_prior");
  std::string error;
  ASSERT_FALSE(test::TrainSmallPrior(dir, "grasp", 30, &error).empty()) << error;
  const auto shot = (dir / "explorer.png").string();
  const auto r = test::RunPacstudio("gui --task grasp --seed 2 --prior '" + (dir / "prior").string() + "' --frames 40 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(shot);
  ASSERT_FALSE(img.empty());
  int magenta = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 300; x < img.cols - 330; ++x) {  // the viewport
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[2] > 200 && p[0] > 180 && p[1] < 120) ++magenta;
    }
  }
  EXPECT_GT(magenta, 30) << "no grasp marker in " << shot;
}

// Push: the explorer rolls the prior out from the environment's start in its
// worker and draws the gripper's path, green on success, red on failure.
TEST(StudioTest, LatentExplorerDrawsThePushPriorsPath) {
  const auto dir = test::OutputDir("studio_prior_push");
  std::string error;
  ASSERT_FALSE(test::TrainSmallPrior(dir, "push-easy", 3, &error).empty()) << error;
  const auto shot = (dir / "explorer.png").string();
  const auto r = test::RunPacstudio("gui --task push-easy --seed 2 --prior '" + (dir / "prior").string() + "' --quit-when-logged 'latent explorer: push-easy environment 0 of seed 2, rollout: ' --quit-after 600 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string line = "latent explorer: push-easy environment 0 of seed 2, rollout: ";
  const auto logged = r.err.find(line);
  ASSERT_NE(logged, std::string::npos) << r.err;
  const bool success = r.err.compare(logged + line.size(), 7, "success") == 0;
  const cv::Mat img = cv::imread(shot);
  ASSERT_FALSE(img.empty());
  const int path = success ? CountViewportColour(img, 60, 220, 90) : CountViewportColour(img, 235, 60, 50);
  EXPECT_GT(path, 40) << "no " << (success ? "green" : "red") << " path in " << shot;
}

// The Prior section's evaluation is the rollout path `rollout --policy prior`
// takes: on the shipped grasp prior (trained, so its outcomes vary), the
// same successes on the same validation environments and latents, and in
// the environments its demonstrations were recorded in.
TEST(StudioTest, ThePriorSectionsEvaluationIsTheRolloutVerbs) {
  const std::string prior = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/../docs/results/paper-2026-12-16/grasp/prior";
  ASSERT_TRUE(std::filesystem::exists(prior + "/prior.pt")) << prior;
  const auto verb = test::RunPacstudio("rollout --task grasp --policy prior --checkpoint '" + prior + "' --envs 0:48 --json", "env -u DISPLAY");
  ASSERT_EQ(verb.exit_code, 0) << verb.err;
  const auto j = nlohmann::json::parse(verb.out);
  int successes = 0;
  for (const auto& e : j.at("per_episode")) successes += e.at("success").get<bool>() ? 1 : 0;
  EXPECT_GT(successes, 0) << "the shipped prior failed everywhere: the comparison shows little";
  EXPECT_LT(successes, 48) << "the shipped prior succeeded everywhere: the comparison shows little";
  const auto r = test::RunPacstudio("gui --task grasp --prior '" + prior + "' --evaluate-prior 48 --quit-when-logged 'prior: [0-9]+ of 48 validation environments succeeded' --quit-after 500");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("prior: " + std::to_string(successes) + " of 48 validation environments succeeded"), std::string::npos)
      << "rollout --policy prior: " << successes << " of 48\n" << r.err;
}

// The Guarantee planner section on the shipped grasp posterior gives the
// plan verb's answer, and says so in the window.
TEST(StudioTest, TheGuaranteePlannerGivesThePlanVerbsAnswer) {
  const std::string dir = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/../docs/results/paper-2026-12-16/grasp";
  const auto verb = test::RunPacstudio("plan --target-success 0.9 --posterior '" + dir + "/posterior' --json", "env -u DISPLAY");
  ASSERT_EQ(verb.exit_code, 0) << verb.err;
  const long long n = nlohmann::json::parse(verb.out).at("answer").at("n_envs").get<long long>();
  const auto shot = (test::OutputDir("studio_plan") / "plan.png").string();
  const auto r = test::RunPacstudio("gui --task grasp --prior '" + dir + "/prior' --posterior '" + dir +
                                    "/posterior' --plan-target 0.9 --quit-when-logged 'planner: N = [0-9]+ reaches' --quit-after 300 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("planner: N = " + std::to_string(n) + " reaches guaranteed success >= 0.9 "), std::string::npos)
      << "plan: N = " << n << "\n" << r.err;
  EXPECT_FALSE(cv::imread(shot).empty()) << shot;
}

// Watching a prior fail: a policy the studio runs, that nobody takes over,
// ends as `rollout` says it ends, its cost to the printed digit. The
// environment is the first of push-hard's validation environments 0..99
// where `rollout` says the shipped prior of 30 push-easy demos fails. Which
// environments those are depends on the CPU's float sums: 15 first on the
// hosts this test was written on, 10 (then 18, 43, 73, 74, 77) on the host
// of 2026-12-21's afternoon, where it succeeds in 15. A failure is what
// shows that the studio runs the policy as `rollout` does: done with its
// actions rounded to float32, as the studio once did, the prior succeeded
// in environment 15 on the first hosts.
TEST(StudioTest, APolicyNobodyTakesOverEndsAsRolloutSays) {
  const std::string prior = std::string(PACSTUDIO_TEST_SOURCE_DIR) + "/../docs/results/regimes-2026-12-20/push-easy-expert-30/push-easy/prior";
  const auto verb = test::RunPacstudio("rollout --task push-hard --policy prior --checkpoint '" + prior + "' --envs 0:100 --seed 3 --json", "env -u DISPLAY");
  ASSERT_EQ(verb.exit_code, 0) << verb.err;
  const nlohmann::json episodes = nlohmann::json::parse(verb.out).at("per_episode");
  nlohmann::json e;
  for (const auto& episode : episodes) {
    if (!episode.at("success").get<bool>()) {
      e = episode;
      break;
    }
  }
  ASSERT_FALSE(e.is_null()) << "the prior succeeds in all of push-hard's validation environments 0..99: the comparison shows little";
  const int env = e.at("index").get<int>();
  const auto shot = (test::OutputDir("studio_watch") / "fails.png").string();
  const auto r = test::RunPacstudio("gui --task push-hard --seed 3 --env " + std::to_string(env) + " --prior '" + prior +
                                    "' --takeover-at 100000 --quit-when-logged 'policy, not taken over' --quit-after 600 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string line = "push-hard policy, not taken over: ";
  const auto logged = r.err.find(line);
  ASSERT_NE(logged, std::string::npos) << r.err;
  char outcome[16] = {};
  double cost = -1.0;
  ASSERT_EQ(std::sscanf(r.err.c_str() + logged + line.size(), "%15s (cost %lf)", outcome, &cost), 2) << r.err;
  EXPECT_EQ(std::string(outcome), e.at("success").get<bool>() ? "success" : "failure") << r.err;
  EXPECT_NEAR(cost, e.at("cost").get<double>(), 5e-7) << r.err;
  EXPECT_FALSE(cv::imread(shot).empty()) << shot;
}

// Taking over in the studio: the Prior section's policy drives environment
// 5 (the latent 'teleop --takeover-at' gives it) until decision 3 or the
// scripted W key, whichever comes first; W pushes the box home; the success
// is saved into the section's dataset as a correction, which retrains the
// prior from its checkpoint and compares validation success before and after.
TEST(StudioTest, ATakeoverIsSavedAsACorrectionAndRetrainsThePrior) {
  const auto dir = test::OutputDir("studio_takeover");
  std::string error;
  const auto prior = test::TrainSmallPrior(dir, "push-easy", 3, &error);
  ASSERT_FALSE(prior.empty()) << error;
  const auto demos = dir / "demos.hdf5", keys = dir / "keys.txt";
  std::ofstream(keys) << "3 100000 w\n";
  const auto shot = (dir / "takeover.png").string();
  const auto r = test::RunPacstudio("gui --task push-easy --env 5 --prior '" + prior.string() + "' --dataset '" + demos.string() + "' --keys '" +
                                    keys.string() + "' --takeover-at 3 --retrain-epochs 1 --evaluate-prior 2 --quit-when-logged 'prior: retrained .* before' " +
                                    "--quit-after 900 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("prior: correction saved to " + demos.string() + " as demo_4"), std::string::npos) << r.err;
  const Dataset d = Dataset::Open(demos);
  ASSERT_EQ(d.demos().size(), 5u);
  ASSERT_TRUE(d.demos()[4].correction());
  EXPECT_GE(d.demos()[4].takeover_step, 0);
  EXPECT_LE(d.demos()[4].takeover_step, 3);
  EXPECT_TRUE(d.demos()[4].success);
  const auto meta = test::ReadJson(dir / "prior-corrected" / "prior.json");
  EXPECT_EQ(meta["fine_tuned_from"]["epochs_done"].get<int>(), 3);
  EXPECT_EQ(meta["dataset"]["corrections"]["in_file"].get<int>(), 1);
  EXPECT_NE(r.err.find("on demos and 1 corrections; validation success on 2 environments: before "), std::string::npos) << r.err;
  EXPECT_FALSE(cv::imread(shot).empty()) << shot;
}

// DIR/prior, a push prior of a few demos, and DIR/post, one NES epoch of it on 2 environments.
void SmallPushPosteriorIn(const std::filesystem::path& dir) {
  std::string error;
  ASSERT_FALSE(test::TrainSmallPrior(dir, "push-easy", 3, &error).empty()) << error;
  ASSERT_EQ(test::RunPacstudio("train-posterior --checkpoint '" + (dir / "prior").string() + "' --n-envs 2 --epochs 1 --out '" + (dir / "post").string() + "'", "env -u DISPLAY").exit_code, 0);
}

// Taking over from a posterior sample: with --posterior and no --prior the
// Posterior section runs z = mu + sigma eps (eps the latent rollout gives
// environment 5) until decision 3 or the scripted W; the success is saved
// into the dataset as a correction of the posterior, though the Prior
// section was never opened.
TEST(StudioTest, ATakeoverFromAPosteriorSampleIsSavedAsItsCorrection) {
  const auto dir = test::OutputDir("studio_posterior_takeover");
  ASSERT_NO_FATAL_FAILURE(SmallPushPosteriorIn(dir));
  const auto demos = dir / "demos.hdf5", keys = dir / "keys.txt";
  std::ofstream(keys) << "3 100000 w\n";
  const auto r = test::RunPacstudio("gui --task push-easy --env 5 --posterior '" + (dir / "post").string() + "' --dataset '" + demos.string() +
                                    "' --keys '" + keys.string() + "' --takeover-at 3 --quit-when-logged 'prior: (correction saved|the correction in)' --quit-after 600");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("posterior: a sample of " + (dir / "post").string() + " drives environment 5 until decision 3"), std::string::npos) << r.err;
  ASSERT_NE(r.err.find("prior: correction saved to " + demos.string() + " as demo_4"), std::string::npos) << r.err;
  const Dataset d = Dataset::Open(demos);
  ASSERT_EQ(d.demos().size(), 5u);
  ASSERT_TRUE(d.demos()[4].correction());
  EXPECT_LE(d.demos()[4].takeover_step, 3);
  const DemoRecord c = d.Read("demo_4");
  EXPECT_EQ(c.policy["kind"], "posterior");
}

// The Samples view: K prior and K posterior policies rolled out in the
// environment on screen, their paths drawn green (success) or red (failure).
TEST(StudioTest, SamplesViewDrawsPriorAndPosteriorPolicies) {
  const auto dir = test::OutputDir("studio_posterior");
  ASSERT_NO_FATAL_FAILURE(SmallPushPosteriorIn(dir));
  ASSERT_EQ(test::RunPacstudio("bound --posterior '" + (dir / "post").string() + "' --samples 1", "env -u DISPLAY").exit_code, 0);
  const auto shot = (dir / "samples.png").string();
  const auto r = test::RunPacstudio("gui --task push-easy --seed 2 --posterior '" + (dir / "post").string() + "' --quit-when-logged 'samples view: environment 0 of seed 2' --quit-after 600 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The Posterior section shows the guarantee of its certificate, both statements of push's.
  EXPECT_NE(r.err.find("posterior: certificate verifies: guaranteed success "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected cost at most "), std::string::npos) << r.err;
  const std::string line = "samples view: environment 0 of seed 2: prior ";
  const auto logged = r.err.find(line);
  ASSERT_NE(logged, std::string::npos) << r.err;
  int prior_ok = -1, posterior_ok = -1, k1 = 0, k2 = 0;
  ASSERT_EQ(std::sscanf(r.err.c_str() + logged + line.size(), "%d / %d succeed, posterior %d / %d", &prior_ok, &k1, &posterior_ok, &k2), 4);
  EXPECT_EQ(k1, 10);
  EXPECT_EQ(k2, 10);
  const cv::Mat img = cv::imread(shot);
  ASSERT_FALSE(img.empty());
  const int green = CountViewportColour(img, 60, 220, 90), red = CountViewportColour(img, 235, 60, 50);
  if (prior_ok + posterior_ok > 0) {
    EXPECT_GT(green, 30) << "successes but no green path in " << shot;
  }
  if (prior_ok + posterior_ok < 20) {
    EXPECT_GT(red, 30) << "failures but no red path in " << shot;
  }
  // Opened for its Samples view, the viewport is framed on the workspace
  // (the reports' figures' viewpoint): the 20 paths cover some 950 pixels,
  // about 200 from the default view.
  EXPECT_GT(green + red, 450) << "the viewport is not framed on the samples in " << shot;
  // The posterior edited after its bound: the section shows no guarantee and says which hash differs.
  const auto file = dir / "post" / "posterior.json";
  nlohmann::json post = test::ReadJson(file);
  post["best"]["log_var"][0] = post["best"]["log_var"][0].get<double>() - 0.5;
  std::ofstream(file) << post.dump();
  const auto edited = test::RunPacstudio("gui --task push-easy --seed 2 --posterior '" + (dir / "post").string() + "' --frames 3");
  ASSERT_EQ(edited.exit_code, 0) << edited.err;
  EXPECT_EQ(edited.err.find("certificate verifies"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("posterior: no guarantee shown: the posterior's hash differs"), std::string::npos) << edited.err;
}

// The hard-environment finder: the Samples view's K prior and K posterior
// policies in each of a range of test environments; it opens the hardest,
// whose Samples view then counts the same successes.
TEST(StudioTest, HardEnvironmentFinderOpensTheHardestWithTheSameCounts) {
  const auto dir = test::OutputDir("studio_hard_envs");
  ASSERT_NO_FATAL_FAILURE(SmallPushPosteriorIn(dir));
  const auto shot = (dir / "finder.png").string();
  const auto r = test::RunPacstudio("gui --task push-easy --seed 2 --posterior '" + (dir / "post").string() + "' --find-hard 1:4 --quit-when-logged 'hard environments: test environments' --quit-when-logged 'samples view: environment [1-9]' --quit-after 900 --screenshot '" + shot + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string line = "hard environments: test environments 1..3: prior ";
  const auto found = r.err.find(line);
  ASSERT_NE(found, std::string::npos) << r.err;
  int prior_all = -1, n1 = 0, post_all = -1, n2 = 0, prior_ok = -1, k1 = 0, post_ok = -1, k2 = 0;
  long long hardest = -1;
  ASSERT_EQ(std::sscanf(r.err.c_str() + found + line.size(), "%d / %d succeed, posterior %d / %d; hardest %lld: prior %d / %d, posterior %d / %d",
                        &prior_all, &n1, &post_all, &n2, &hardest, &prior_ok, &k1, &post_ok, &k2), 9) << r.err;
  EXPECT_EQ(n1, 30);
  EXPECT_EQ(n2, 30);
  EXPECT_EQ(k1, 10);
  EXPECT_GE(hardest, 1);
  EXPECT_LE(hardest, 3);
  EXPECT_LE(prior_ok * 3, prior_all) << "the hardest has more prior successes than the mean";
  // The studio moved to it, and its Samples view agrees.
  const std::string view = "samples view: environment " + std::to_string(hardest) + " of seed 2: prior " + std::to_string(prior_ok) +
                           " / 10 succeed, posterior " + std::to_string(post_ok) + " / 10";
  EXPECT_NE(r.err.find(view, found), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pac
