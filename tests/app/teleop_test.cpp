// Headless teleoperation as a user (or a script) drives it: the real binary,
// a fake spacenavd on a UNIX socket, scripted keys, real datasets.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "datasets/hdf5_dataset.h"
#include "tests/support/fake_spacenavd.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

using Axes = test::FakeSpacenavd::Axes;
constexpr Axes kForward{0, 0, -350, 0, 0, 0};  // the puck pushed away from the user, fully
constexpr Axes kBackward{0, 0, 350, 0, 0, 0};

Eigen::Vector3d Position(const nlohmann::json& pose) {
  const auto& p = pose.at("position_m");
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

struct TeleopRun {
  nlohmann::json json;
  Eigen::Vector3d move;  // end - start
};

// `pacstudio teleop --headless --device spacemouse` against the daemon (started here).
TeleopRun RunWithDaemon(test::FakeSpacenavd& daemon, const std::filesystem::path& socket, double duration_s,
                        const std::string& task = "grasp") {
  daemon.Start();
  const auto r = test::RunPacstudio("teleop --headless --task " + task + " --device spacemouse --duration " +
                                        std::to_string(duration_s) + " --json",
                                    "env SPNAV_SOCKET='" + socket.string() + "'");
  daemon.Stop();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  TeleopRun run;
  run.json = nlohmann::json::parse(r.out);
  run.move = Position(run.json["end"]) - Position(run.json["start"]);
  EXPECT_TRUE(run.json["spacemouse"]["connected"].get<bool>()) << r.out;
  return run;
}

TEST(TeleopTest, SustainedSpaceMouseMotionMovesTheGripperThatWay) {
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_sustained");
  test::FakeSpacenavd daemon(socket);
  daemon.AddMotion(0.5, 1.5, kForward);
  const TeleopRun run = RunWithDaemon(daemon, socket, 2.0);
  // One second at full deflection, 0.15 m/s: forward (+x), nothing else.
  EXPECT_GT(run.move.x(), 0.10) << run.json.dump(2);
  EXPECT_LT(run.move.x(), 0.17);
  EXPECT_LT(std::abs(run.move.y()), 0.01);
  EXPECT_LT(std::abs(run.move.z()), 0.01);
  EXPECT_GE(run.json["spacemouse"]["events"].get<int>(), 50);
}

TEST(TeleopTest, ReversedMotionBringsTheGripperBack) {
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_reverse");
  test::FakeSpacenavd daemon(socket);
  daemon.AddMotion(0.5, 1.3, kForward);
  daemon.AddMotion(1.3, 2.1, kBackward);
  const TeleopRun run = RunWithDaemon(daemon, socket, 2.6);
  EXPECT_LT(run.move.norm(), 0.015) << run.json.dump(2);
}

TEST(TeleopTest, NoEventsLeaveTheGripperStill) {
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_still");
  test::FakeSpacenavd daemon(socket);
  const TeleopRun run = RunWithDaemon(daemon, socket, 1.5);
  EXPECT_LT(run.move.norm(), 0.002) << run.json.dump(2);
}

TEST(TeleopTest, ABacklogOfAThousandEventsCausesNoLag) {
  // 1000 queued motion events at once, then nothing. Draining them all in a
  // tick and keeping the latest moves the gripper for the timeout only
  // (0.15 s); one event per tick would keep it moving for 16 s.
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_burst");
  test::FakeSpacenavd daemon(socket);
  daemon.AddBurst(0.5, 1000, kForward);
  const TeleopRun run = RunWithDaemon(daemon, socket, 2.5);
  EXPECT_EQ(run.json["spacemouse"]["events"].get<int>(), 1000) << run.json.dump(2);
  EXPECT_LT(run.move.norm(), 0.04) << run.json.dump(2);
}

// A daemon that accepts the connection and closes it at once: libspnav's
// handshake then writes into a closed socket, which killed the process
// with SIGPIPE (exit 141); now the device is simply not connected.
TEST(TeleopTest, ADaemonThatHangsUpAtOnceIsNotConnectedAndNothingDies) {
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_hangup");
  std::filesystem::remove(socket);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, socket.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 8), 0);
  std::atomic<bool> stop{false};
  std::thread hangup([&] {
    while (!stop) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) ::close(::accept(fd, nullptr, nullptr));
    }
  });
  const auto r = test::RunPacstudio("teleop --headless --task grasp --device spacemouse --duration 0.5 --json", "env SPNAV_SOCKET='" + socket.string() + "'");
  stop = true;
  hangup.join();
  ::close(fd);
  std::filesystem::remove(socket);
  ASSERT_EQ(r.exit_code, 0) << "exit " << r.exit_code << ": " << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["displacement_m"].get<double>(), 1e-3);
}

TEST(TeleopTest, NoDaemonIsSaidAndNothingMoves) {
  const auto socket = test::FakeSpacenavd::SocketPath("teleop_nodaemon");
  const auto r = test::RunPacstudio("teleop --headless --task grasp --device spacemouse --duration 0.5 --json",
                                    "env SPNAV_SOCKET='" + socket.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["spacemouse"]["connected"].get<bool>());
  EXPECT_NE(j["spacemouse"]["status"].get<std::string>().find("no spacenavd"), std::string::npos);
  EXPECT_NE(j["spacemouse"]["status"].get<std::string>().find(socket.string()), std::string::npos);
  EXPECT_LT(j["displacement_m"].get<double>(), 1e-3);
}

TEST(TeleopTest, KeyboardScriptDrivesTheNavigationPrimitives) {
  const auto dir = test::OutputDir("teleop_nav_keys");
  std::ofstream(dir / "keys.txt") << "# two steps forward, then a turn\n0.2 0.2 up\n0.5 0.5 up\n0.9 0.9 left\n";
  const auto r = test::RunPacstudio("teleop --headless --task nav --device keyboard --keys '" + (dir / "keys.txt").string() +
                                    "' --duration 1.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["displacement_m"].get<double>(), 0.40, 1e-6);  // two primitives of 0.20 m
  EXPECT_NEAR(std::remainder(j["end"]["yaw_rad"].get<double>() - j["start"]["yaw_rad"].get<double>(), 2 * M_PI), 0.20, 1e-6);
}

TEST(TeleopTest, ABadKeyScriptIsNamedWithItsLine) {
  const auto dir = test::OutputDir("teleop_bad_keys");
  std::ofstream(dir / "keys.txt") << "0.5 1.0 w\n1.0 2.0 q\n";
  const auto r = test::RunPacstudio("teleop --headless --task grasp --device keyboard --keys '" + (dir / "keys.txt").string() + "' --duration 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("keys.txt, line 2: unknown key 'q'"), std::string::npos) << r.err;
}

TEST(TeleopTest, RecordedPushDemoByKeyboardIsValidAndReplaysExactly) {
  // Enter starts recording; W pushes the box straight ahead at 0.1 m/s, 5 Hz decisions.
  const auto dir = test::OutputDir("teleop_record_push");
  std::ofstream(dir / "keys.txt") << "0.1 0.1 enter\n0.3 6.5 w\n";
  const auto file = dir / "push.hdf5";
  const auto r = test::RunPacstudio("teleop --headless --task push-easy --env 3 --device keyboard --keys '" +
                                    (dir / "keys.txt").string() + "' --duration 6.5 --keep-failed --json --out '" + file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["demos_saved"].get<int>(), 1) << r.out;
  const Dataset d = Dataset::Open(file);
  ASSERT_EQ(d.demos().size(), 1u);
  const DemoRecord demo = d.Read("demo_0");
  EXPECT_EQ(demo.demo, -1);  // by hand
  EXPECT_EQ(demo.env.index, 3);
  ASSERT_GT(demo.num_samples(), 10);
  for (const auto& a : demo.actions) EXPECT_NEAR(a[0], 0.02f, 1e-6f);  // 0.1 m/s for 0.2 s, straight ahead
  EXPECT_EQ(demo.depth.size(), demo.actions.size());
  const auto v = test::RunPacstudio("dataset validate '" + file.string() + "'");
  EXPECT_EQ(v.exit_code, 0) << v.err;
  const auto rep = test::RunPacstudio("dataset replay '" + file.string() + "' --json");
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const auto rj = nlohmann::json::parse(rep.out);
  EXPECT_EQ(rj[0]["stored_success"], rj[0]["replayed_success"]);
  EXPECT_EQ(rj[0]["max_depth_difference_m"].get<double>(), 0.0);
}

}  // namespace
}  // namespace pac
