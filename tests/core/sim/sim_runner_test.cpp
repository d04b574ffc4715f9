#include "core/sim/sim_runner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace pac {
namespace {

// Polls the runner until `done` holds for its snapshot or 5 s pass.
template <typename Pred>
SimSnapshot WaitFor(const SimRunner& sim, Pred done) {
  SimSnapshot s;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    sim.Sync(s);
    if (done(s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  } while (std::chrono::steady_clock::now() < end);
  return s;
}

TEST(SimRunnerTest, TheFirstSnapshotIsThereAtOnce) {
  // A GUI may Sync before the simulation thread has run at all.
  for (int i = 0; i < 20; ++i) {
    SimRunner sim(LoadScene("tabletop"), /*play=*/true);
    SimSnapshot s;
    sim.Sync(s);
    ASSERT_EQ(s.poses.size(), sim.scene().bodies.size());
    EXPECT_GE(s.version, 1u);
  }
}

TEST(SimRunnerTest, StepsExactlyWhenPausedAndStepped) {
  SimRunner sim(LoadScene("tabletop"), /*play=*/false);
  sim.Post({SimIntent::Type::kStep, 10});
  sim.Post({SimIntent::Type::kStep, 1});
  const SimSnapshot s = WaitFor(sim, [](const SimSnapshot& x) { return x.steps == 11; });
  EXPECT_EQ(s.steps, 11);
  EXPECT_FALSE(s.playing);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  SimSnapshot later;
  sim.Sync(later);
  EXPECT_EQ(later.steps, 11);  // paused: nothing more
  EXPECT_EQ(later.poses.size(), sim.scene().bodies.size());
}

TEST(SimRunnerTest, PlaysInRealTimeThenPausesAndResets) {
  SimRunner sim(LoadScene("tabletop"), /*play=*/true);
  sim.Post({SimIntent::Type::kSetRealTimeFactor, 2.0});
  const SimSnapshot s = WaitFor(sim, [](const SimSnapshot& x) { return x.time_s > 0.4; });
  EXPECT_TRUE(s.playing);
  EXPECT_GT(s.time_s, 0.4);
  EXPECT_DOUBLE_EQ(s.target_real_time_factor, 2.0);
  sim.Post({SimIntent::Type::kPause, 0});
  const SimSnapshot paused = WaitFor(sim, [](const SimSnapshot& x) { return !x.playing; });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  SimSnapshot still;
  sim.Sync(still);
  EXPECT_EQ(still.steps, paused.steps);
  sim.Post({SimIntent::Type::kReset, 0});
  const SimSnapshot reset = WaitFor(sim, [](const SimSnapshot& x) { return x.steps == 0; });
  EXPECT_EQ(reset.steps, 0);
  EXPECT_DOUBLE_EQ(reset.time_s, 0.0);
}

}  // namespace
}  // namespace pac
