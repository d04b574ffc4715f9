#include "core/render/renderer.h"

#include <map>

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>

#include "core/render/gl_context.h"
#include "core/util/assets.h"
#include "core/util/error.h"

namespace pac {
namespace {

GLuint CompileShader(GLenum type, const std::string& source, const std::string& name) {
  const GLuint s = glCreateShader(type);
  const char* src = source.c_str();
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    glDeleteShader(s);
    throw GraphicsError("shader " + name + " does not compile: " + log);
  }
  return s;
}

GLuint LoadProgram(const std::string& name) {
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, ReadTextFile(AssetPath("shaders/" + name + ".vert")), name + ".vert");
  const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, ReadTextFile(AssetPath("shaders/" + name + ".frag")), name + ".frag");
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof(log), nullptr, log);
    glDeleteProgram(p);
    throw GraphicsError("shader program " + name + " does not link: " + log);
  }
  return p;
}

// A mesh in GPU buffers: interleaved position and normal, 32-bit indices.
struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;

  explicit GpuMesh(const TriangleMesh& m) {
    std::vector<float> interleaved;
    interleaved.reserve(m.vertices.size() * 6);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      interleaved.insert(interleaved.end(), {m.vertices[i].x(), m.vertices[i].y(), m.vertices[i].z(),
                                             m.normals[i].x(), m.normals[i].y(), m.normals[i].z()});
    }
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)), interleaved.data(),
                 GL_STATIC_DRAW);
    glGenBuffers(1, &ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
                 m.indices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<const void*>(3 * sizeof(float)));
    glBindVertexArray(0);
    count = static_cast<GLsizei>(m.indices.size());
  }
  ~GpuMesh() {
    glDeleteBuffers(1, &ebo);
    glDeleteBuffers(1, &vbo);
    glDeleteVertexArrays(1, &vao);
  }
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;
};

struct DrawVisual {
  std::unique_ptr<GpuMesh> mesh;
  Eigen::Matrix4f X_BV;
  Eigen::Vector3f color;
};

struct DrawBody {
  std::vector<DrawVisual> visuals;
  GLuint id = 0;
};

}  // namespace

struct Renderer::Impl {
  GLuint scene_program = 0;
  GLuint lines_program = 0;
  // Set 0 is SetBodies'; AddScene adds 1, 2, ... `current` is what Render
  // without a set draws.
  std::map<BodySet, std::vector<DrawBody>> sets;
  BodySet current = 0, next = 1;
  // The ground grid's line buffer, rebuilt when its parameters change.
  GLuint grid_vao = 0, grid_vbo = 0;
  GLsizei grid_count = 0;
  Eigen::Vector3d grid_key = Eigen::Vector3d::Constant(-1.0);

  void UpdateGrid(const RenderOptions& o) {
    const Eigen::Vector3d key(o.grid_z_m, o.grid_half_extent_m, o.grid_spacing_m);
    if (key == grid_key) return;
    grid_key = key;
    std::vector<float> v;
    const int n = static_cast<int>(o.grid_half_extent_m / o.grid_spacing_m);
    const auto e = static_cast<float>(n * o.grid_spacing_m);
    const auto z = static_cast<float>(o.grid_z_m + 1e-3);  // just above the ground, no z-fighting
    for (int i = -n; i <= n; ++i) {
      const auto c = static_cast<float>(i * o.grid_spacing_m);
      v.insert(v.end(), {c, -e, z, c, e, z, -e, c, z, e, c, z});
    }
    if (grid_vao == 0) {
      glGenVertexArrays(1, &grid_vao);
      glGenBuffers(1, &grid_vbo);
    }
    glBindVertexArray(grid_vao);
    glBindBuffer(GL_ARRAY_BUFFER, grid_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    glBindVertexArray(0);
    grid_count = static_cast<GLsizei>(v.size() / 3);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  if (!epoxy_has_gl_extension("GL_ARB_framebuffer_object") && epoxy_gl_version() < 30) {
    throw GraphicsError("OpenGL 3.3 is required, the context offers " + CurrentGlDescription());
  }
  impl_->scene_program = LoadProgram("scene");
  impl_->lines_program = LoadProgram("lines");
}

Renderer::~Renderer() {
  impl_->sets.clear();
  if (impl_->grid_vao != 0) {
    glDeleteBuffers(1, &impl_->grid_vbo);
    glDeleteVertexArrays(1, &impl_->grid_vao);
  }
  glDeleteProgram(impl_->scene_program);
  glDeleteProgram(impl_->lines_program);
}

namespace {

std::vector<DrawBody> Upload(const std::vector<VisualBody>& bodies) {
  std::vector<DrawBody> out;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    DrawBody body;
    body.id = static_cast<GLuint>(i + 1);
    for (const Visual& v : bodies[i].visuals) {
      body.visuals.push_back({std::make_unique<GpuMesh>(Tessellate(v.shape)), v.X_BV.matrix().cast<float>(), v.color});
    }
    out.push_back(std::move(body));
  }
  return out;
}

}  // namespace

void Renderer::SetBodies(const std::vector<VisualBody>& bodies) {
  impl_->sets[0] = Upload(bodies);
  impl_->current = 0;
}

void Renderer::SetScene(const SceneDesc& scene) { SetBodies(SceneVisualBodies(scene)); }

Renderer::BodySet Renderer::AddScene(const SceneDesc& scene) {
  const BodySet set = impl_->next++;
  impl_->sets[set] = Upload(SceneVisualBodies(scene));
  impl_->current = set;
  return set;
}

void Renderer::RemoveBodies(BodySet set) {
  if (set == 0) return;
  impl_->sets.erase(set);
  if (impl_->current == set) impl_->current = 0;
}

void Renderer::Render(const Camera& camera, const std::vector<Eigen::Isometry3d>& poses, const RenderOptions& o,
                      RenderTarget& target) {
  Render(impl_->current, camera, poses, o, target);
}

void Renderer::Render(BodySet set, const Camera& camera, const std::vector<Eigen::Isometry3d>& poses, const RenderOptions& o,
                      RenderTarget& target) {
  static const std::vector<DrawBody> kNone;
  const auto found = impl_->sets.find(set);
  const std::vector<DrawBody>& bodies = found != impl_->sets.end() ? found->second : kNone;
  if (poses.size() != bodies.size()) {
    throw std::invalid_argument("Render: " + std::to_string(poses.size()) + " poses for " +
                                std::to_string(bodies.size()) + " bodies");
  }
  target.Resize(camera.width, camera.height);
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer());
  glViewport(0, 0, camera.width, camera.height);
  const GLenum draw_buffers[] = {o.write_colour ? GLenum{GL_COLOR_ATTACHMENT0} : GLenum{GL_NONE},
                                 o.write_ids ? GLenum{GL_COLOR_ATTACHMENT1} : GLenum{GL_NONE}};
  glDrawBuffers(2, draw_buffers);  // a clear of a GL_NONE buffer below clears nothing
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  const float bg[4] = {o.background.x(), o.background.y(), o.background.z(), 1.0f};
  const GLuint no_id[4] = {0, 0, 0, 0};
  const float far_depth = 1.0f;
  glClearBufferfv(GL_COLOR, 0, bg);
  glClearBufferuiv(GL_COLOR, 1, no_id);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);

  const Eigen::Matrix4f view_proj = camera.GlProjection() * camera.View();
  const Eigen::Vector3f eye = camera.X_WC.translation().cast<float>();
  const GLuint p = impl_->scene_program;
  glUseProgram(p);
  glUniformMatrix4fv(glGetUniformLocation(p, "u_view_proj"), 1, GL_FALSE, view_proj.data());
  glUniform3fv(glGetUniformLocation(p, "u_light_dir_w"), 1, o.light_dir_W.data());
  glUniform3fv(glGetUniformLocation(p, "u_eye_w"), 1, eye.data());
  const GLint loc_model = glGetUniformLocation(p, "u_model");
  const GLint loc_normal = glGetUniformLocation(p, "u_normal_matrix");
  const GLint loc_color = glGetUniformLocation(p, "u_color");
  const GLint loc_id = glGetUniformLocation(p, "u_body_id");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (i < o.hidden.size() && o.hidden[i]) continue;
    const DrawBody& b = bodies[i];
    glUniform1ui(loc_id, b.id);
    const Eigen::Matrix4f X_WB = poses[i].matrix().cast<float>();
    for (const DrawVisual& v : b.visuals) {
      const Eigen::Matrix4f model = X_WB * v.X_BV;
      const Eigen::Matrix3f normal = model.topLeftCorner<3, 3>().inverse().transpose();
      glUniformMatrix4fv(loc_model, 1, GL_FALSE, model.data());
      glUniformMatrix3fv(loc_normal, 1, GL_FALSE, normal.data());
      glUniform3fv(loc_color, 1, v.color.data());
      glBindVertexArray(v.mesh->vao);
      glDrawElements(GL_TRIANGLES, v.mesh->count, GL_UNSIGNED_INT, nullptr);
    }
  }

  if (o.draw_grid) {
    impl_->UpdateGrid(o);
    const GLuint lp = impl_->lines_program;
    glUseProgram(lp);
    glUniformMatrix4fv(glGetUniformLocation(lp, "u_view_proj"), 1, GL_FALSE, view_proj.data());
    glUniform4f(glGetUniformLocation(lp, "u_color"), 0.85f, 0.88f, 0.92f, 0.35f);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glBindVertexArray(impl_->grid_vao);
    glDrawArrays(GL_LINES, 0, impl_->grid_count);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glBindVertexArray(0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

RenderTarget::RenderTarget() = default;

RenderTarget::~RenderTarget() {
  if (fbo_ != 0) {
    glDeleteFramebuffers(1, &fbo_);
    const GLuint textures[] = {color_, ids_, depth_};
    glDeleteTextures(3, textures);
  }
}

void RenderTarget::Resize(int width, int height) {
  if (width == width_ && height == height_ && fbo_ != 0) return;
  if (width <= 0 || height <= 0) throw std::invalid_argument("RenderTarget: non-positive size");
  if (fbo_ == 0) {
    glGenFramebuffers(1, &fbo_);
    glGenTextures(1, &color_);
    glGenTextures(1, &ids_);
    glGenTextures(1, &depth_);
  }
  width_ = width;
  height_ = height;
  auto setup = [&](GLuint tex, GLint internal, GLenum format, GLenum type, GLint filter) {
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  };
  setup(color_, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, GL_LINEAR);
  setup(ids_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, GL_NEAREST);
  setup(depth_, GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, ids_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw GraphicsError("offscreen framebuffer " + std::to_string(width) + " x " + std::to_string(height) +
                        " is incomplete (status " + std::to_string(status) + ")");
  }
}

namespace {
// Reads one attachment of `fbo` bottom-up, then flips rows so that row 0 is the top.
template <typename T>
void ReadFlipped(GLuint fbo, GLenum attachment, GLenum format, GLenum type, int channels, int w, int h,
                 std::vector<T>& data) {
  data.resize(static_cast<std::size_t>(w) * h * channels);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  if (attachment != GL_DEPTH_ATTACHMENT) glReadBuffer(attachment);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, format, type, data.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  FlipRows(data, static_cast<std::size_t>(w) * static_cast<std::size_t>(channels), h);
}
}  // namespace

void RenderTarget::ReadRgb(RgbImage& out) const {
  out.Resize(width_, height_);
  ReadFlipped(fbo_, GL_COLOR_ATTACHMENT0, GL_RGB, GL_UNSIGNED_BYTE, 3, width_, height_, out.data);
}

void RenderTarget::ReadMask(MaskImage& out) const {
  out.Resize(width_, height_);
  ReadFlipped(fbo_, GL_COLOR_ATTACHMENT1, GL_RED_INTEGER, GL_UNSIGNED_INT, 1, width_, height_, out.data);
}

void RenderTarget::ReadDepth(double near_m, double far_m, DepthImage& out) const {
  ReadFlipped(fbo_, GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT, GL_FLOAT, 1, width_, height_, depth_scratch_);
  out.Resize(width_, height_);
  // Window depth d in [0, 1] -> NDC z = 2 d - 1 -> z_C = 2 f n / (f + n - z_ndc (f - n)).
  // The far plane's pixels (nothing drawn) are 0: a select after the
  // arithmetic, not a branch around it.
  const double n = near_m, f = far_m;
  const float* in = depth_scratch_.data();
  float* z = out.data.data();
  for (std::size_t i = 0; i < depth_scratch_.size(); ++i) {
    const double d = in[i];
    const double z_ndc = 2.0 * d - 1.0;
    const auto metres = static_cast<float>(2.0 * f * n / (f + n - z_ndc * (f - n)));
    z[i] = d >= 1.0 ? 0.0f : metres;
  }
}

void RenderCameraImages(Renderer& renderer, RenderTarget& target, const Camera& camera,
                        const std::vector<Eigen::Isometry3d>& poses, CameraImages& out, const RenderOptions& options) {
  renderer.Render(camera, poses, options, target);
  target.ReadRgb(out.rgb);
  target.ReadDepth(camera.near_m, camera.far_m, out.depth);
  target.ReadMask(out.mask);
}

}  // namespace pac
