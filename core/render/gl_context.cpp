#include "core/render/gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/util/error.h"
#include "core/util/log.h"

namespace pac {

GraphicsMode ParseGraphicsMode(const std::string& s) {
  if (s == "window") return GraphicsMode::kWindow;
  if (s == "egl") return GraphicsMode::kEgl;
  throw UsageError("unknown graphics mode '" + s + "' (window, egl)");
}

const char* GraphicsModeName(GraphicsMode mode) { return mode == GraphicsMode::kWindow ? "window" : "egl"; }

bool DisplayAvailable() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(var);
    if (v != nullptr && *v != '\0') return true;
  }
  return false;
}

GraphicsMode DefaultGraphicsMode() { return DisplayAvailable() ? GraphicsMode::kWindow : GraphicsMode::kEgl; }

std::string CurrentGlDescription() {
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s != nullptr ? s : "?");
  };
  return str(GL_VENDOR) + " " + str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

namespace {

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

// One EGL display per process, initialised once and shared by every thread's
// context (eglTerminate would pull it from under the other threads).
struct SharedDisplay {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
  std::string error;
};

std::vector<EGLDeviceEXT> QueryDevices(const char* client_ext) {
  if (!HasExtension(client_ext, "EGL_EXT_device_enumeration") && !HasExtension(client_ext, "EGL_EXT_device_base")) {
    return {};
  }
  EGLint n = 0;
  if (!eglQueryDevicesEXT(0, nullptr, &n) || n <= 0) return {};
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
  eglQueryDevicesEXT(n, devices.data(), &n);
  devices.resize(static_cast<std::size_t>(n));
  return devices;
}

// The first EGL device of an NVIDIA GPU, if any.
std::optional<std::size_t> NvidiaDevice(const std::vector<EGLDeviceEXT>& devices) {
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const char* ext = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
    if (ext != nullptr && HasExtension(ext, "EGL_NV_device_cuda")) return i;
  }
  return std::nullopt;
}

// Whether EGL initialises on the device (checked before preferring it to Mesa's surfaceless platform).
bool InitialisesOn(EGLDeviceEXT device) {
  const EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
  EGLint major = 0, minor = 0;
  return d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor) == EGL_TRUE;
}

SharedDisplay OpenDisplay() {
  SharedDisplay out;
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const char* device_env = std::getenv("PACSTUDIO_EGL_DEVICE");
  const bool want_device = device_env != nullptr && *device_env != '\0';
  const auto devices = QueryDevices(client_ext);

  auto open_device = [&](std::size_t index) {
    if (index >= devices.size()) {
      out.error = "PACSTUDIO_EGL_DEVICE=" + std::to_string(index) + " but EGL lists " + std::to_string(devices.size()) +
                  " device(s)";
      return;
    }
    out.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[index], nullptr);
    const char* dev_ext = eglQueryDeviceStringEXT(devices[index], EGL_EXTENSIONS);
    out.platform = "device " + std::to_string(index) + " (" + (dev_ext != nullptr ? dev_ext : "") + ")";
  };

  if (want_device) {
    char* end = nullptr;
    const long index = std::strtol(device_env, &end, 10);
    if (end == device_env || *end != '\0' || index < 0) {
      throw UsageError(std::string("PACSTUDIO_EGL_DEVICE must be a device index (0, 1, ...), not '") + device_env + "'");
    }
    open_device(static_cast<std::size_t>(index));
  } else if (const auto gpu = NvidiaDevice(devices); gpu && InitialisesOn(devices[*gpu])) {
    // An NVIDIA GPU's EGL device (its driver advertises EGL_NV_device_cuda): rendering on the GPU.
    open_device(*gpu);
  } else if (HasExtension(client_ext, "EGL_MESA_platform_surfaceless")) {
    out.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    out.platform = "surfaceless";
  } else if (!devices.empty()) {
    open_device(0);
  } else {
    out.error = "EGL offers neither Mesa's surfaceless platform nor a device (client extensions: " +
                std::string(client_ext != nullptr ? client_ext : "none") +
                "); install libegl-mesa0 and libgl1-mesa-dri for software rendering";
  }
  if (out.display == EGL_NO_DISPLAY) {
    if (out.error.empty()) out.error = "eglGetPlatformDisplay failed for " + out.platform;
    return out;
  }
  EGLint major = 0, minor = 0;
  if (!eglInitialize(out.display, &major, &minor)) {
    out.error = "eglInitialize failed on " + out.platform + " (EGL error " + std::to_string(eglGetError()) + ")";
    out.display = EGL_NO_DISPLAY;
    return out;
  }
  out.platform += ", EGL " + std::to_string(major) + "." + std::to_string(minor);
  return out;
}

const SharedDisplay& Display() {
  static std::once_flag once;
  static SharedDisplay display;
  std::call_once(once, [] { display = OpenDisplay(); });
  return display;
}

}  // namespace

struct EglContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

EglContext::EglContext() : impl_(std::make_unique<Impl>()) {
  const SharedDisplay& d = Display();
  if (d.display == EGL_NO_DISPLAY) {
    throw GraphicsError("cannot open an EGL display: " + d.error);
  }
  impl_->display = d.display;
  if (!eglBindAPI(EGL_OPENGL_API)) throw GraphicsError("EGL cannot bind the desktop OpenGL API");

  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint num_configs = 0;
  if (!eglChooseConfig(d.display, config_attribs, &config, 1, &num_configs) || num_configs < 1) {
    const char* ext = eglQueryString(d.display, EGL_EXTENSIONS);
    if (!HasExtension(ext, "EGL_KHR_no_config_context")) {
      throw GraphicsError("EGL on " + d.platform + " offers no OpenGL configuration");
    }
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  impl_->context = eglCreateContext(d.display, config, EGL_NO_CONTEXT, context_attribs);
  if (impl_->context == EGL_NO_CONTEXT) {
    throw GraphicsError("EGL on " + d.platform + " cannot create an OpenGL 3.3 core context");
  }
  MakeCurrent();
  description_ = "EGL " + d.platform + ": " + CurrentGlDescription();
}

EglContext::~EglContext() {
  if (eglGetCurrentContext() == impl_->context) {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(impl_->display, impl_->context);
}

void EglContext::MakeCurrent() {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context)) {
    throw GraphicsError("eglMakeCurrent failed (a context is current on one thread at a time)");
  }
}

void EglContext::ReleaseCurrent() { eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

}  // namespace pac
