// The plots' tick values: round numbers covering the range, never a wall of them.
#include <gtest/gtest.h>

#include "ui/curves.h"
#include "ui/plot.h"

namespace pac {
namespace {

TEST(PlotTest, NiceTicksAreRoundAndCoverTheRange) {
  const auto t = NiceTicks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.2 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(NiceTicks(1.0, 350.0, 4), (std::vector<double>{100.0, 200.0, 300.0}));
  EXPECT_EQ(NiceTicks(1.0, 20.0, 4), (std::vector<double>{5.0, 10.0, 15.0, 20.0}));
  const auto small = NiceTicks(0.0011, 0.0079, 3);  // 0.002, 0.004, 0.006
  ASSERT_EQ(small.size(), 3u);
  EXPECT_NEAR(small.front(), 0.002, 1e-12);
  EXPECT_LE(NiceTicks(-3.0, 1e6, 6).size(), 7u);
  EXPECT_TRUE(NiceTicks(1.0, 1.0, 5).empty());
  EXPECT_TRUE(NiceTicks(2.0, 1.0, 5).empty());
}

// A vacuous bound estimate (below 0) is drawn on the axis and the legend says so; a sound one is drawn as it is.
TEST(PlotTest, APosteriorPlotDrawsAVacuousEstimateAtZeroAndSaysSo) {
  std::vector<NesEpochStats> h(3);
  const double maurer[] = {1.4, 1.02, 0.3};  // bound estimates -0.4, -0.02, 0.7
  for (int i = 0; i < 3; ++i) {
    h[i].epoch = i + 1;
    h[i].empirical_cost = 0.2;
    h[i].maurer = maurer[i];
  }
  const PlotSpec p = PosteriorSuccessPlot(h, 0.55, std::nullopt, std::nullopt);
  ASSERT_GE(p.series.size(), 2u);
  const PlotSeries& estimate = p.series[1];
  ASSERT_EQ(estimate.y.size(), 3u);
  EXPECT_EQ(estimate.y[0], 0.0);
  EXPECT_EQ(estimate.y[1], 0.0);
  EXPECT_NEAR(estimate.y[2], 0.7, 1e-12);
  EXPECT_EQ(estimate.label, "estimate 1 - (C_hat + sqrt R), at 0 where vacuous");
  for (const double y : p.series[0].y) EXPECT_NEAR(y, 0.8, 1e-12);  // the training success, untouched
  h.erase(h.begin(), h.begin() + 2);
  const PlotSpec sound = PosteriorSuccessPlot(h, 0.55, std::nullopt, std::nullopt);
  EXPECT_EQ(sound.series[1].label, "estimate 1 - (C_hat + sqrt R)");
  ASSERT_EQ(sound.series[1].y.size(), 1u);
  EXPECT_NEAR(sound.series[1].y[0], 0.7, 1e-12);
}

}  // namespace
}  // namespace pac
