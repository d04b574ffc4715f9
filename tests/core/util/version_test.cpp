// The program's build ID, read from its own loaded ELF notes, is the one
// the linker wrote into the file (as binutils' readelf reports it), and
// empty only for a binary linked without one.
#include "core/util/version.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

namespace pac {
namespace {

std::string ReadelfNotes(const std::string& file) {
  std::string out;
  if (std::FILE* p = popen(("readelf -n '" + file + "' 2>/dev/null").c_str(), "r")) {
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
    pclose(p);
  }
  return out;
}

TEST(VersionTest, BuildIdIsTheOneTheLinkerWroteIntoTheBinary) {
  // The test's own file (readelf's /proc/self would be readelf).
  const std::string notes = ReadelfNotes(std::filesystem::read_symlink("/proc/self/exe").string());
  ASSERT_NE(notes.find("NT_"), std::string::npos) << "readelf (binutils) did not read this test's binary:\n" << notes;
  std::smatch m;
  const std::regex re("Build ID: ([0-9a-f]+)");
  const std::string expected = std::regex_search(notes, m, re) ? m[1].str() : std::string();
  EXPECT_EQ(BuildId(), expected);
  if (!expected.empty()) {
    EXPECT_GE(BuildId().size(), 16u);
  }
}

}  // namespace
}  // namespace pac
