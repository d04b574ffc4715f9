// The plots' tick values: round numbers covering the range, never a wall of them.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pac
