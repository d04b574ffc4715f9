// Whether a frame draws what the last one drew, on ImGui's real draw data:
// the same panels twice are the same, and each thing a person would see
// change (a number in a text, a moved window, another picture, a resize) is not.
#include "ui/drawn_frame.h"

#include <gtest/gtest.h>
#include <imgui.h>

#include <cstdint>
#include <functional>

namespace pac {
namespace {

class DrawnFrameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(800, 600);
    io.DeltaTime = 1.0f / 60.0f;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the atlas NewFrame needs; no GL here
  }
  void TearDown() override { ImGui::DestroyContext(); }

  // One frame of a panel with a text, a progress bar and a picture; true when it draws as the last did.
  bool Frame(const char* text, float progress, std::uintptr_t texture, ImVec2 pos = ImVec2(10, 10)) {
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(300, 200), ImGuiCond_Always);
    ImGui::Begin("panel");
    ImGui::TextUnformatted(text);
    ImGui::ProgressBar(progress);
    ImGui::Image(reinterpret_cast<ImTextureID>(texture), ImVec2(64, 64));
    ImGui::End();
    ImGui::Render();
    return drawn_.Same(*ImGui::GetDrawData());
  }

  DrawnFrame drawn_;
};

TEST_F(DrawnFrameTest, TheSamePanelsAreTheSameAndEachVisibleChangeIsNot) {
  EXPECT_FALSE(Frame("epoch 3/50", 0.25f, 7)) << "nothing drawn before the first frame";
  Frame("epoch 3/50", 0.25f, 7);  // ImGui settles a new window's size over its first frames
  EXPECT_TRUE(Frame("epoch 3/50", 0.25f, 7)) << "the same panel twice";
  EXPECT_TRUE(Frame("epoch 3/50", 0.25f, 7));
  EXPECT_FALSE(Frame("epoch 4/50", 0.25f, 7)) << "one digit of a text";
  EXPECT_TRUE(Frame("epoch 4/50", 0.25f, 7));
  EXPECT_FALSE(Frame("epoch 4/50", 0.27f, 7)) << "a progress bar moved";
  EXPECT_FALSE(Frame("epoch 4/50", 0.27f, 8)) << "another texture";
  EXPECT_FALSE(Frame("epoch 4/50", 0.27f, 8, ImVec2(11, 10))) << "the window moved by a pixel";
  EXPECT_TRUE(Frame("epoch 4/50", 0.27f, 8, ImVec2(11, 10)));
  ImGui::GetIO().DisplaySize = ImVec2(801, 600);
  EXPECT_FALSE(Frame("epoch 4/50", 0.27f, 8, ImVec2(11, 10))) << "the window was resized";
}

}  // namespace
}  // namespace pac
