#include "core/util/log.h"

#include <gtest/gtest.h>

namespace pac {
namespace {

TEST(LogTest, ReadersGetNewEntriesInOrderAndTheRingKeepsTheNewest) {
  Log::Get().SetEchoLevel(LogLevel::kError);
  const auto before = Log::Get().Since(0);
  const std::uint64_t start = before.empty() ? 0 : before.back().seq;
  for (int i = 0; i < 2500; ++i) LogInfo("entry " + std::to_string(i));
  const auto entries = Log::Get().Since(start);
  ASSERT_EQ(entries.size(), 2000u);  // the ring's size
  EXPECT_EQ(entries.back().message, "entry 2499");
  EXPECT_EQ(entries.front().message, "entry 500");
  for (std::size_t i = 1; i < entries.size(); ++i) EXPECT_EQ(entries[i].seq, entries[i - 1].seq + 1);
  EXPECT_TRUE(Log::Get().Since(entries.back().seq).empty());
  Log::Get().SetEchoLevel(LogLevel::kInfo);
}

}  // namespace
}  // namespace pac
