#include "ui/figures.h"

#include <epoxy/gl.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdint>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/assets.h"
#include "core/util/atomic_file.h"
#include "datasets/image_io.h"

namespace pac {

void RenderImGuiInto(const RenderTarget& target, float r, float g, float b) {
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer());
  const GLenum color_only = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &color_only);
  glViewport(0, 0, target.width(), target.height());
  glClearColor(r, g, b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

namespace {

// The reports' font, where Debian's fonts-dejavu-core put it; ImGui's own otherwise.
constexpr const char* kFontFile = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
constexpr float kFontPixels = 17.0f;

}  // namespace

struct FigureCanvas::Impl {
  EglContext context;
  ImGuiContext* imgui = nullptr;
  RenderTarget target;
  std::unique_ptr<Renderer> renderer;
};

FigureCanvas::FigureCanvas() : impl_(std::make_unique<Impl>()) {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  impl_->imgui = ImGui::CreateContext();
  ImGui::SetCurrentContext(impl_->imgui);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  ImGui::StyleColorsLight();
  if (std::filesystem::exists(kFontFile)) {
    io.Fonts->AddFontFromFileTTF(kFontFile, kFontPixels);
  } else {
    ImFontConfig c;
    c.SizePixels = kFontPixels;
    io.Fonts->AddFontDefault(&c);
  }
  ImGui_ImplOpenGL3_Init("#version 330 core");
  ImGui::SetCurrentContext(previous);
}

FigureCanvas::~FigureCanvas() {
  impl_->context.MakeCurrent();
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(impl_->imgui);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(impl_->imgui);
  ImGui::SetCurrentContext(previous == impl_->imgui ? nullptr : previous);
  impl_->renderer.reset();
}

Renderer& FigureCanvas::renderer() {
  impl_->context.MakeCurrent();
  if (!impl_->renderer) impl_->renderer = std::make_unique<Renderer>();
  return *impl_->renderer;
}

namespace {

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    out += {k[(v >> 18) & 63], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {k[(v >> 18) & 63], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += {k[(v >> 18) & 63], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

std::filesystem::path Beside(const std::filesystem::path& png, const char* extension) {
  std::filesystem::path p = png;
  return p.replace_extension(extension);
}

}  // namespace

void FigureCanvas::Save(const std::filesystem::path& png, int width, int height, const std::function<void(ImDrawList*, ImVec2)>& draw) {
  Draw(png, width, height, draw);
  // The SVG of a picture (a render with overlays): the PNG itself, embedded,
  // so that every figure has its SVG; plots get vector ones (SavePlots).
  const std::string bytes = ReadTextFile(png);
  char head[256];
  std::snprintf(head, sizeof head,
                "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n"
                "<image width=\"%d\" height=\"%d\" href=\"data:image/png;base64,",
                width, height, width, height, width, height);
  WriteTextAtomically(Beside(png, ".svg"), std::string(head) + Base64(bytes) + "\"/>\n</svg>\n");
}

void FigureCanvas::Draw(const std::filesystem::path& png, int width, int height, const std::function<void(ImDrawList*, ImVec2)>& draw) {
  impl_->context.MakeCurrent();
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(impl_->imgui);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* list = ImGui::GetBackgroundDrawList();
  list->AddRectFilled(ImVec2(0, 0), io.DisplaySize, IM_COL32(255, 255, 255, 255));
  draw(list, io.DisplaySize);
  ImGui::Render();
  impl_->target.Resize(width, height);
  RenderImGuiInto(impl_->target, 1.0f, 1.0f, 1.0f);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  RgbImage image;
  impl_->target.ReadRgb(image);
  if (png.has_parent_path()) EnsureWritableDir(png.parent_path());
  // Whole or not at all (NAME.tmp.png, renamed): the pipeline rewrites its
  // report while a run goes on, and a reader or a kill may come mid-write.
  const auto tmp = png.parent_path() / (png.stem().string() + ".tmp" + png.extension().string());
  WriteFileAtomically(png, tmp, [&](const std::filesystem::path& p) { WritePng(p, image); });
  ImGui::SetCurrentContext(previous);
}

void FigureCanvas::SavePlot(const std::filesystem::path& png, int width, int height, const PlotSpec& spec) {
  SavePlots(png, width, height, {spec});
}

void FigureCanvas::SavePlots(const std::filesystem::path& png, int width, int height, const std::vector<PlotSpec>& specs) {
  const int n = std::max<int>(1, static_cast<int>(specs.size()));
  constexpr float kInset = 8.0f;
  std::string svg;
  Draw(png, width * n, height, [&](ImDrawList* d, ImVec2) {
    for (int i = 0; i < static_cast<int>(specs.size()); ++i) {
      const float x0 = static_cast<float>(i * width);
      DrawPlot(d, ImVec2(x0 + kInset, kInset), ImVec2(x0 + static_cast<float>(width) - kInset, static_cast<float>(height) - kInset),
               specs[static_cast<std::size_t>(i)], PlotTheme::kLight);
    }
    // The same plots as vectors, measured with the same font in the same frame.
    // ImGui sizes a font by its ascent to descent (SizePixels), CSS by its em:
    // DejaVu Sans's ascent and descent are 1901 and 483 of its 2048 units an em.
    const bool dejavu = std::filesystem::exists(kFontFile);
    svg = PlotsSvg(specs, width, height, kInset, PlotTheme::kLight, dejavu ? "DejaVu Sans" : "sans-serif",
                   dejavu ? kFontPixels * 2048.0f / (1901.0f + 483.0f) : kFontPixels);
  });
  WriteTextAtomically(Beside(png, ".svg"), svg);
  WriteTextAtomically(Beside(png, ".csv"), PlotsCsv(specs));
}

}  // namespace pac
