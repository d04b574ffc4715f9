#pragma once
// GUI-thread helpers for showing CPU images in ImGui.
#include <epoxy/gl.h>
#include <imgui.h>

#include <cstdint>

#include "core/render/image.h"

namespace pac {

inline ImTextureID ToImTexture(unsigned texture) { return reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(texture)); }

// An RGBA texture the GUI uploads CPU images into.
class GlTexture {
 public:
  GlTexture() { glGenTextures(1, &id_); }
  ~GlTexture() { glDeleteTextures(1, &id_); }
  GlTexture(const GlTexture&) = delete;
  GlTexture& operator=(const GlTexture&) = delete;

  void Upload(const RgbaImage& image) {
    glBindTexture(GL_TEXTURE_2D, id_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 image.data.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  unsigned id() const { return id_; }

 private:
  GLuint id_ = 0;
};

// An image as RGBA for a texture: RGB with opaque alpha, or depth colourised.
RgbaImage ToRgba(const RgbImage& rgb);
RgbaImage ToRgba(const DepthImage& depth);

}  // namespace pac
