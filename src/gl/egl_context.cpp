// The EGL backend: a headless, surfaceless core-profile context.
//
// Displays are tried in this order: the EGL devices of EGL_EXT_platform_device
// with hardware ones first (a server GPU without a window system), then
// software devices, then Mesa's surfaceless platform. The context renders to
// framebuffer objects only (EGL_KHR_surfaceless_context: no pbuffer).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <map>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"

namespace lamina {

namespace {

bool has_extension(const char* list, const std::string& name) {
  if (!list) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(" " + name + " ") != std::string::npos;
}

std::string egl_error_name(EGLint error) {
  switch (error) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(error);
  }
}

// eglInitialize is not reference counted: two contexts on one device share
// its EGLDisplay, and terminating it under the other would break that one.
std::map<EGLDisplay, int>& display_users() {
  static std::map<EGLDisplay, int> users;
  return users;
}

void release_display(EGLDisplay display) {
  auto& users = display_users();
  if (--users[display] <= 0) {
    users.erase(display);
    eglTerminate(display);
  }
}

struct Candidate {
  std::string name;   // for messages: "device 0 (hardware)", "surfaceless"
  EGLenum platform = 0;
  void* native = nullptr;
};

std::vector<Candidate> display_candidates(std::vector<std::string>& problems) {
  std::vector<Candidate> hardware, software, fallback;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    problems.push_back("no eglGetPlatformDisplayEXT");
    return {};
  }
  if (has_extension(client, "EGL_EXT_platform_device")) {
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string =
        reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLint count = 0;
    if (query_devices && query_devices(0, nullptr, &count) && count > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
      query_devices(count, devices.data(), &count);
      for (EGLint i = 0; i < count; ++i) {
        const char* extensions = query_device_string ? query_device_string(devices[size_t(i)], EGL_EXTENSIONS) : "";
        const bool is_software = has_extension(extensions, "EGL_MESA_device_software");
        Candidate c{"device " + std::to_string(i) + (is_software ? " (software)" : ""), EGL_PLATFORM_DEVICE_EXT,
                    devices[size_t(i)]};
        (is_software ? software : hardware).push_back(c);
      }
    } else {
      problems.push_back("EGL_EXT_platform_device lists no devices");
    }
  }
  if (has_extension(client, "EGL_MESA_platform_surfaceless"))
    fallback.push_back(Candidate{"surfaceless", EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY});
  std::vector<Candidate> all = hardware;
  all.insert(all.end(), software.begin(), software.end());
  all.insert(all.end(), fallback.begin(), fallback.end());
  if (all.empty()) problems.push_back("neither EGL_EXT_platform_device nor EGL_MESA_platform_surfaceless");
  return all;
}

class EglContext final : public Context {
 public:
  EglContext() {
    std::vector<std::string> problems;
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    for (const Candidate& c : display_candidates(problems)) {
      std::string problem;
      if (try_display(get_platform_display, c, problem)) {
        platform_ = c.name;
        try {
          initialize_gl(&eglGetProcAddress);
        } catch (...) {
          release();
          throw;
        }
        return;
      }
      problems.push_back(c.name + ": " + problem);
    }
    std::string all;
    for (const std::string& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw_gl("egl", "no headless 3.3+ core context (" + all + ")");
  }
  ~EglContext() override { release(); }

  void make_current() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw_gl("egl", "eglMakeCurrent failed (" + egl_error_name(eglGetError()) + ")");
    bind_loader();
  }
  Backend backend() const override { return Backend::egl; }
  void release_current() noexcept override {
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }

 private:
  bool try_display(PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display, const Candidate& c, std::string& problem) {
    EGLDisplay display = get_platform_display(c.platform, c.native, nullptr);
    if (display == EGL_NO_DISPLAY) {
      problem = "no display (" + egl_error_name(eglGetError()) + ")";
      return false;
    }
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) {
      problem = "eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
      return false;
    }
    ++display_users()[display];
    const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
    if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) {
      problem = "no EGL_KHR_surfaceless_context";
      release_display(display);
      return false;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      problem = "no desktop OpenGL (eglBindAPI)";
      release_display(display);
      return false;
    }
    // Surface type 0: any config, since the context never draws to an EGL surface.
    const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(display, config_attributes, &config, 1, &configs) || configs == 0) {
      if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
        problem = "no OpenGL config";
        release_display(display);
        return false;
      }
      config = EGL_NO_CONFIG_KHR;
    }
    for (const auto& [want_major, want_minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
      const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                           want_major,
                                           EGL_CONTEXT_MINOR_VERSION,
                                           want_minor,
                                           EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                           EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                           EGL_NONE};
      EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
      if (context == EGL_NO_CONTEXT) continue;
      if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
        display_ = display;
        context_ = context;
        return true;
      }
      eglDestroyContext(display, context);
    }
    problem = "no 3.3+ core context (" + egl_error_name(eglGetError()) + ")";
    release_display(display);
    return false;
  }

  void release() {
    if (context_ == EGL_NO_CONTEXT) return;
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    release_display(display_);
    context_ = EGL_NO_CONTEXT;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<Context> create_egl_context() { return std::make_unique<EglContext>(); }

}  // namespace lamina
