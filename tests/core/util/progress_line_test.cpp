// The progress line in its two forms: redrawn on a terminal, whole lines in a log.
#include "core/util/progress_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace pac {
namespace {

// Everything written to a temporary file.
std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;) s.push_back(static_cast<char>(c));
  return s;
}

std::size_t Count(const std::string& s, char c) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), c)); }

TEST(ProgressLineTest, ALogGetsTheFirstAndLastOfAFastJobAsWholeLines) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressLine line(f, /*terminal=*/false, /*interval_s=*/3600.0);
    for (int i = 1; i <= 1000; ++i) line.Update(Sprintf("%d / 1000 rollouts", i), i == 1000);
    line.Update("1000 / 1000 rollouts", true);  // the pool may report the end twice
    line.Finish();
    line.Update("posterior: 1 / 5 test environments");  // a new phase starts a line at once
  }
  const std::string s = Contents(f);
  std::fclose(f);
  EXPECT_EQ(s, "1 / 1000 rollouts\n1000 / 1000 rollouts\nposterior: 1 / 5 test environments\n");
  EXPECT_EQ(Count(s, '\r'), 0u);
}

TEST(ProgressLineTest, ALogWithoutAWaitGetsEveryChange) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressLine line(f, false, 0.0);
  for (int i = 1; i <= 5; ++i) line.Update(Sprintf("%d / 5", i));
  line.Update("5 / 5");  // unchanged: not written again
  EXPECT_EQ(Contents(f), "1 / 5\n2 / 5\n3 / 5\n4 / 5\n5 / 5\n");
  std::fclose(f);
}

TEST(ProgressLineTest, ATerminalRedrawsInPlaceAndBlanksALongerLine) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressLine line(f, /*terminal=*/true, /*interval_s=*/3600.0);
  line.Update("epoch 3: 10 / 1000 rollouts");
  line.Update("epoch 3: 11 / 1000 rollouts");  // within the interval: skipped
  line.Update("epoch 3: done", true);          // the last is always drawn
  line.Clear();
  line.Update("x");
  line.Finish();
  const std::string s = Contents(f);
  std::fclose(f);
  const std::string first = "\repoch 3: 10 / 1000 rollouts";
  const std::string last = "\repoch 3: done" + std::string(first.size() - 1 - 13, ' ');
  const std::string blank = "\r" + std::string(13, ' ') + "\r";  // the padding is blank already
  EXPECT_EQ(s, first + last + blank + "\rx\n");
  EXPECT_EQ(Count(s, '\n'), 1u);
}

TEST(ProgressLineTest, DurationsReadAsAPersonSaysThem) {
  EXPECT_EQ(FormatDuration(40.2), "40 s");
  EXPECT_EQ(FormatDuration(89.0), "89 s");
  EXPECT_EQ(FormatDuration(12 * 60.0 + 10), "12 min");
  EXPECT_EQ(FormatDuration(3.44 * 3600.0), "3.4 h");
  EXPECT_EQ(FormatDuration(-1.0), "unknown");
}

TEST(ProgressLineTest, SprintfFormatsLongText) {
  const std::string long_word(5000, 'a');
  EXPECT_EQ(Sprintf("%s %d", long_word.c_str(), 7), long_word + " 7");
  EXPECT_EQ(Sprintf("%.3f", 0.5), "0.500");
}

}  // namespace
}  // namespace pac
