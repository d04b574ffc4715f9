#pragma once
// The Log panel (GUI thread): the process log's recent lines (core/util/log.h),
// coloured by level, kept scrolled to the newest; and the watch of
// --quit-when-logged, on which the tests wait: its expressions must match
// log lines in their order, and the frame that saw the last one is kept.
#include <imgui.h>

#include <cstdint>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "core/util/log.h"

namespace pac {

class LogPanel {
 public:
  // Throws UsageError naming an expression that is not a regular expression (ECMAScript).
  explicit LogPanel(const std::vector<std::string>& quit_when_logged);
  // Takes the new lines (matching them in order) and draws the panel; `frame`: the studio's frame count.
  void Draw(ImVec2 pos, ImVec2 size, int frame);
  // The last expression matched `frames_after` frames before `frame` or earlier (the screen shows what it reports).
  bool quit_when_ready(int frame, int frames_after) const { return quit_when_frame_ >= 0 && frame >= quit_when_frame_ + frames_after; }
  // The last expression has matched: the frames towards quitting are being counted.
  bool quit_when_seen() const { return quit_when_frame_ >= 0; }
  // The first expression not matched yet; empty when all are.
  std::string quit_when_awaited() const;

 private:
  std::vector<LogEntry> log_;  // the newest 1000
  std::uint64_t last_seq_ = 0;
  bool scroll_ = false;
  std::vector<std::pair<std::string, std::regex>> quit_when_;
  std::size_t quit_when_next_ = 0;  // the first of them not logged yet
  int quit_when_frame_ = -1;        // the frame that saw the last
};

}  // namespace pac
