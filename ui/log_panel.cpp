#include "ui/log_panel.h"

#include "core/util/error.h"
#include "ui/panel_layout.h"

namespace pac {

LogPanel::LogPanel(const std::vector<std::string>& quit_when_logged) {
  for (const auto& p : quit_when_logged) {
    try {
      quit_when_.emplace_back(p, std::regex(p));
    } catch (const std::regex_error& e) {
      throw UsageError("--quit-when-logged '" + p + "' is not a regular expression: " + e.what());
    }
  }
}

std::string LogPanel::quit_when_awaited() const {
  return quit_when_next_ < quit_when_.size() ? quit_when_[quit_when_next_].first : std::string();
}

void LogPanel::Draw(ImVec2 pos, ImVec2 size, int frame) {
  for (auto& e : Log::Get().Since(last_seq_)) {
    last_seq_ = e.seq;
    if (quit_when_next_ < quit_when_.size() && std::regex_search(e.message, quit_when_[quit_when_next_].second) &&
        ++quit_when_next_ == quit_when_.size()) {
      quit_when_frame_ = frame;
    }
    log_.push_back(std::move(e));
    scroll_ = true;
  }
  if (log_.size() > 1000) log_.erase(log_.begin(), log_.begin() + static_cast<std::ptrdiff_t>(log_.size() - 1000));
  BeginPanel("Log", pos, size);
  for (const auto& e : log_) {
    const ImVec4 color = e.level == LogLevel::kError     ? ImVec4(1.0f, 0.45f, 0.4f, 1.0f)
                         : e.level == LogLevel::kWarning ? ImVec4(1.0f, 0.8f, 0.35f, 1.0f)
                                                         : ImVec4(0.85f, 0.85f, 0.85f, 1.0f);
    ImGui::TextColored(color, "[%8.3f] %-7s %s", e.time_s, LogLevelName(e.level), e.message.c_str());
  }
  if (scroll_) {
    ImGui::SetScrollHereY(1.0f);
    scroll_ = false;
  }
  ImGui::End();
}

}  // namespace pac
