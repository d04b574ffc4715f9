#pragma once
// Whether a frame of ImGui draws the same as the one before it, so that the
// window can wait for input instead of drawing the same picture 60 times a
// second (ui/frame_loop.cpp). Under llvmpipe an idle studio's frames took
// most of a core that its training and rollouts run on.
#include <imgui.h>

#include <cstddef>
#include <vector>

namespace pac {

// What ImGui drew in a frame, byte for byte: the display, each list's
// vertices and indices, each command's clip rectangle, texture and range.
// Two frames with the same bytes look the same but for what their textures
// hold, which the client says (FrameClient::live).
class DrawnFrame {
 public:
  // Takes this frame's draw data: true when its bytes are the last frame's.
  bool Same(const ImDrawData& d) {
    now_.clear();
    Put(&d.DisplayPos, sizeof d.DisplayPos);
    Put(&d.DisplaySize, sizeof d.DisplaySize);
    Put(&d.FramebufferScale, sizeof d.FramebufferScale);
    for (int i = 0; i < d.CmdListsCount; ++i) {
      const ImDrawList& list = *d.CmdLists[i];
      Put(list.VtxBuffer.Data, static_cast<std::size_t>(list.VtxBuffer.Size) * sizeof(ImDrawVert));
      Put(list.IdxBuffer.Data, static_cast<std::size_t>(list.IdxBuffer.Size) * sizeof(ImDrawIdx));
      for (const ImDrawCmd& c : list.CmdBuffer) {
        Put(&c.ClipRect, sizeof c.ClipRect);
        Put(&c.TextureId, sizeof c.TextureId);
        Put(&c.VtxOffset, sizeof c.VtxOffset);
        Put(&c.IdxOffset, sizeof c.IdxOffset);
        Put(&c.ElemCount, sizeof c.ElemCount);
      }
    }
    const bool same = now_ == before_;
    now_.swap(before_);
    return same;
  }

 private:
  void Put(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    now_.insert(now_.end(), b, b + n);
  }
  std::vector<unsigned char> now_, before_;
};

}  // namespace pac
