#include "ui/dataset_panel.h"

#include <imgui.h>

#include "ui/widgets.h"

#include <algorithm>
#include <cstdio>

#include "core/util/log.h"

namespace pac {

void DatasetPanel::Load() {
  data_.reset();
  thumbs_.clear();
  train_.clear();
  valid_.clear();
  error_.clear();
  std::error_code ec;
  if (file_.empty() || !std::filesystem::exists(file_, ec)) {
    error_ = file_.empty() ? "" : "no file " + file_ + " yet";
    return;
  }
  loaded_mtime_ = std::filesystem::last_write_time(file_, ec);
  try {
    data_ = Dataset::Open(file_);
    for (const auto& n : data_->Mask("train")) train_.insert(n);
    for (const auto& n : data_->Mask("valid")) valid_.insert(n);
  } catch (const std::exception& e) {
    error_ = e.what();
  }
  selected_ = std::min(selected_, data_ ? static_cast<int>(data_->demos().size()) - 1 : -1);
}

void DatasetPanel::Thumbnail(const DemoSummary& d) {
  auto tex = std::make_unique<GlTexture>();
  const DemoRecord r = data_->Read(d.name);
  if (!r.rgb.empty()) {
    tex->Upload(ToRgba(r.rgb.front()));
  } else if (!r.depth.empty()) {
    tex->Upload(ToRgba(r.depth.front()));
  }
  thumbs_[d.name] = std::move(tex);
}

void DatasetPanel::Replay(TaskRunner& runner, int index) {
  if (!data_ || index < 0 || index >= static_cast<int>(data_->demos().size())) {
    pending_replay_ = index;  // once the file is open
    return;
  }
  const DemoSummary& d = data_->demos()[static_cast<std::size_t>(index)];
  if (d.env.task != runner.task().name()) {
    error_ = d.name + " is a " + d.env.task + " demo: choose that task to replay it";
    return;
  }
  replay_ = std::make_unique<DemoRecord>(data_->Read(d.name));
  TaskIntent in;
  in.type = TaskIntent::Type::kReplay;
  in.spec = replay_->env;
  in.actions = replay_->actions;
  runner.Post(in);
  LogInfo("replaying " + d.name + " of " + file_ + " (environment " + std::to_string(d.env.index) + ", " +
          std::to_string(d.num_samples) + " actions)");
}

const DemoRecord* DatasetPanel::replaying(const TaskSnapshot& snap) const {
  return snap.replay_step >= 0 && replay_ ? replay_.get() : nullptr;
}

void DatasetPanel::Draw(TaskRunner& runner, const TaskSnapshot& snap, const std::string& recording_file, bool file_in_use,
                        std::uint64_t version) {
  if (file_.empty()) file_ = recording_file;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s", file_.c_str());
  ImGui::SetNextItemWidth(-60);
  if (ImGui::InputText("##dataset", buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) {
    file_ = buf;
    loaded_version_ = ~0ull;
  }
  ImGui::SameLine();
  const bool open_clicked = ImGui::Button("Open", ImVec2(-1, 0));
  const bool same = std::filesystem::path(file_) == std::filesystem::path(recording_file);
  // Read again when asked, when the recorder changed it, or when it changed on disk.
  std::error_code ec;
  const auto mtime = std::filesystem::exists(file_, ec) ? std::filesystem::last_write_time(file_, ec) : std::filesystem::file_time_type{};
  if (open_clicked || (same && version != loaded_version_) || loaded_version_ == ~0ull || mtime != loaded_mtime_) {
    loaded_version_ = version;
    Load();
  }
  if (pending_replay_ >= 0 && data_) {
    const int k = pending_replay_;
    pending_replay_ = -1;
    Replay(runner, k);
  }
  if (!error_.empty()) ColouredTextWrapped(ImVec4(1.0f, 0.6f, 0.4f, 1.0f), error_);
  if (!data_) return;
  ImGui::Text("%zu demos, %d samples, %s", data_->demos().size(), data_->total_samples(),
              data_->env_args().value("task", std::string("?")).c_str());
  const float row_h = 36.0f;
  if (ImGui::BeginTable("demos", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp,
                        ImVec2(0, std::min(8.5f, static_cast<float>(data_->demos().size()) + 1.5f) * row_h))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("", ImGuiTableColumnFlags_WidthFixed, row_h);
    ImGui::TableSetupColumn("demo");
    ImGui::TableSetupColumn("env");
    ImGui::TableSetupColumn("len");
    ImGui::TableSetupColumn("ok");
    ImGui::TableHeadersRow();
    bool made_thumbnail = false;  // at most one file read per frame
    ImGuiListClipper clipper;
    clipper.Begin(static_cast<int>(data_->demos().size()), row_h);
    while (clipper.Step()) {
      for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
        const DemoSummary& d = data_->demos()[static_cast<std::size_t>(i)];
        ImGui::TableNextRow(0, row_h);
        ImGui::TableNextColumn();
        if (thumbs_.count(d.name) == 0 && !made_thumbnail) {
          Thumbnail(d);
          made_thumbnail = true;
        }
        if (const auto it = thumbs_.find(d.name); it != thumbs_.end()) {
          ImGui::Image(ToImTexture(it->second->id()), ImVec2(row_h - 4, row_h - 4));
        }
        ImGui::TableNextColumn();
        const char* mark = train_.count(d.name) ? " T" : valid_.count(d.name) ? " V" : "";
        const std::string label = d.name.substr(5) + mark;
        if (ImGui::Selectable(label.c_str(), selected_ == i, ImGuiSelectableFlags_SpanAllColumns, ImVec2(0, row_h - 4))) selected_ = i;
        ImGui::TableNextColumn();
        ImGui::Text("%lld", static_cast<long long>(d.env.index));
        ImGui::TableNextColumn();
        ImGui::Text("%d", d.num_samples);
        ImGui::TableNextColumn();
        ImGui::TextColored(d.success ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(1.0f, 0.45f, 0.4f, 1.0f), d.success ? "yes" : "no");
      }
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("T: mask/train, V: mask/valid");
  if (selected_ < 0 || selected_ >= static_cast<int>(data_->demos().size())) return;
  const std::string name = data_->demos()[static_cast<std::size_t>(selected_)].name;
  if (snap.busy) ImGui::BeginDisabled();
  if (ImGui::Button("Replay", ImVec2(70, 0))) Replay(runner, selected_);
  if (snap.busy) ImGui::EndDisabled();
  ImGui::SameLine();
  if (file_in_use) ImGui::BeginDisabled();
  if (ImGui::Button("Delete", ImVec2(60, 0))) {
    try {
      data_->Delete({name});
      LogInfo("deleted " + name + " from " + file_ + " (the rest renumbered)");
    } catch (const std::exception& e) {
      error_ = e.what();
    }
    Load();
  }
  ImGui::SameLine();
  const auto mark = [&](std::set<std::string>* into) {
    train_.erase(name);
    valid_.erase(name);
    if (into != nullptr) into->insert(name);
    try {
      data_->SetMask("train", {train_.begin(), train_.end()});
      data_->SetMask("valid", {valid_.begin(), valid_.end()});
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  };
  if (ImGui::Button("T")) mark(&train_);
  ImGui::SameLine();
  if (ImGui::Button("V")) mark(&valid_);
  ImGui::SameLine();
  if (ImGui::Button("-")) mark(nullptr);
  if (file_in_use) {
    ImGui::EndDisabled();
    ImGui::TextDisabled("stop recording to edit this file");
  }
}

}  // namespace pac
