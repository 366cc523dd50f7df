#include "lamina/gl/context.h"

#include <glad/gl.h>

#include <cstdint>
#include <cstdlib>

#include "lamina/common/error.h"
#include "lamina/gl/filter_probe.h"
#include "lamina/gl/resources.h"

namespace lamina {

namespace {

// The loader the glad function pointers were last filled from, and the
// context made current last on this process (GL calls are single-threaded here).
GlProcLoader loaded_with = nullptr;
Context* current = nullptr;

constexpr size_t kMaxDebugErrors = 16;

bool color_attachment_complete(GLenum internal_format) {
  GLuint texture = 0, framebuffer = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal_format), 4, 4, 0, GL_RGBA, GL_FLOAT, nullptr);
  glGenFramebuffers(1, &framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &framebuffer);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDeleteTextures(1, &texture);
  while (glGetError() != GL_NO_ERROR) {
  }
  return complete;
}

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

// Receives KHR_debug messages for one context; only errors are kept (the
// callback is enabled for high severity only, which is where Mesa and the
// vendors put GL errors and failed operations).
struct DebugSink {
  static void GLAD_API_PTR receive(GLenum, GLenum type, GLuint, GLenum severity, GLsizei length,
                                   const GLchar* message, const void* user) {
    auto* context = static_cast<Context*>(const_cast<void*>(user));
    if (severity != GL_DEBUG_SEVERITY_HIGH && type != GL_DEBUG_TYPE_ERROR) return;
    if (context->debug_errors_.size() >= kMaxDebugErrors) return;
    context->debug_errors_.push_back(one_line(std::string(message, length >= 0 ? size_t(length) : 0)));
  }
};

std::string_view to_string(Backend backend) {
  switch (backend) {
    case Backend::osmesa: return "osmesa";
    case Backend::egl: return "egl";
    case Backend::glfw: return "glfw";
    case Backend::host: return "host";
  }
  return "unknown";
}

std::optional<Backend> parse_backend(std::string_view text, const std::string& flag) {
  if (text == "auto") return std::nullopt;
  for (Backend b : {Backend::osmesa, Backend::egl, Backend::glfw})
    if (text == to_string(b)) return b;
  throw_usage(flag, "unknown backend '" + std::string(text) + "' (osmesa, egl, glfw or auto)");
}

Context::~Context() {
  if (current == this) current = nullptr;
}

void Context::finish() { glFinish(); }

void Context::make_current_for_teardown() noexcept {
  try {
    make_current();
  } catch (const Error&) {
  }
}

std::vector<std::string> Context::take_debug_errors() {
  std::vector<std::string> errors;
  errors.swap(debug_errors_);
  return errors;
}

void Context::bind_loader() {
  current = this;
  if (loaded_with == loader_) return;
  if (gladLoadGL(reinterpret_cast<GLADloadfunc>(loader_)) == 0) {
    loaded_with = nullptr;
    throw_gl(std::string(to_string(backend())), "the GL loader found no GL functions");
  }
  loaded_with = loader_;
}

void Context::initialize_gl(GlProcLoader loader, bool debug_callback) {
  const std::string name(to_string(backend()));
  loader_ = loader;
  loaded_with = nullptr;
  current = this;
  const int version = gladLoadGL(reinterpret_cast<GLADloadfunc>(loader));
  if (version == 0) throw_gl(name, "the GL loader found no GL functions");
  loaded_with = loader;
  capabilities_.gl_major = GLAD_VERSION_MAJOR(version);
  capabilities_.gl_minor = GLAD_VERSION_MINOR(version);
  auto text = [](GLenum what) {
    const GLubyte* s = glGetString(what);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  renderer_ = text(GL_RENDERER);
  vendor_ = text(GL_VENDOR);
  version_ = text(GL_VERSION);
  if (!capabilities_.at_least(3, 3))
    throw_gl(name, "OpenGL 3.3 core is needed, the context gives " + version_ + " (" + renderer_ + ")");

  Capabilities& caps = capabilities_;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &caps.max_texture_size);
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &caps.max_3d_texture_size);
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &caps.max_texture_buffer_size);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &caps.max_array_texture_layers);
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &caps.max_renderbuffer_size);
  GLint viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  caps.max_viewport_width = viewport[0];
  caps.max_viewport_height = viewport[1];

  caps.khr_debug = debug_callback && glDebugMessageCallback != nullptr && (caps.at_least(4, 3) || GLAD_GL_KHR_debug);
  if (caps.khr_debug) {
    glEnable(GL_DEBUG_OUTPUT);
    // Synchronous, so a message arrives before the call that caused it returns
    // and check_gl() can name that call.
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(&DebugSink::receive, this);
    glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_FALSE);
    glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DEBUG_SEVERITY_HIGH, 0, nullptr, GL_TRUE);
    glDebugMessageControl(GL_DONT_CARE, GL_DEBUG_TYPE_ERROR, GL_DONT_CARE, 0, nullptr, GL_TRUE);
  }
  caps.rgba32f_renderable = color_attachment_complete(GL_RGBA32F);
  caps.rgba16f_renderable = color_attachment_complete(GL_RGBA16F);
  caps.software_rasteriser = renderer_.find("llvmpipe") != std::string::npos || renderer_.find("softpipe") != std::string::npos;
  driver_framebuffer_fetch_ = GLAD_GL_EXT_shader_framebuffer_fetch;
  caps.framebuffer_fetch = driver_framebuffer_fetch_ && paths_.framebuffer_fetch;
  debug_errors_.clear();
  check_gl("querying the context's capabilities");
}

void Context::set_paths(const GlPaths& paths) {
  paths_ = paths;
  capabilities_.framebuffer_fetch = driver_framebuffer_fetch_ && paths_.framebuffer_fetch;
}

bool Context::shader_filtering() const {
  if (paths_.volume_filtering != VolumeFiltering::probe) return paths_.volume_filtering == VolumeFiltering::shader;
  if (!driver_filters_exactly_) driver_filters_exactly_ = probe_linear_3d_filtering().exact();
  return !*driver_filters_exactly_;
}

std::string_view to_string(VolumeFiltering filtering) {
  switch (filtering) {
    case VolumeFiltering::probe: return "probe";
    case VolumeFiltering::driver: return "driver";
    case VolumeFiltering::shader: return "shader";
  }
  return "probe";
}

VolumeFiltering parse_volume_filtering(std::string_view text, const std::string& flag) {
  for (VolumeFiltering f : {VolumeFiltering::probe, VolumeFiltering::driver, VolumeFiltering::shader})
    if (text == to_string(f)) return f;
  throw_usage(flag, "expects probe, driver or shader, got '" + std::string(text) + "'");
}

void parse_gpu_memory_query(std::string_view text, const std::string& flag, GlPaths& paths) {
  if (text == "driver") {
    paths.gpu_memory = GpuMemoryQuery::driver;
    return;
  }
  if (text == "off") {
    paths.gpu_memory = GpuMemoryQuery::off;
    return;
  }
  const std::string s(text);
  char* end = nullptr;
  const long long mb = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || mb <= 0 || mb > (int64_t(1) << 30))
    throw_usage(flag, "expects driver, off or a free GPU memory in MB to simulate, got '" + s + "'");
  paths.gpu_memory = GpuMemoryQuery::simulated;
  paths.simulated_free_kb = int64_t(mb) * 1024;
}

Context* current_context() { return current; }

std::unique_ptr<Context> create_offscreen_context(std::optional<Backend> backend) {
  if (backend == Backend::osmesa) return create_osmesa_context();
  if (backend == Backend::egl) return create_egl_context();
  if (backend == Backend::glfw) throw_gl("glfw", "a GLFW context is a window; it is made by the viewer, not offscreen");
  if (backend == Backend::host) throw_gl("host", "a host's context is made by the host (adopt_current_context)");
  std::string egl_problem;
  try {
    return create_egl_context();
  } catch (const Error& e) {
    egl_problem = e.what();
  }
  try {
    return create_osmesa_context();
  } catch (const Error& e) {
    throw_gl("OpenGL context", "no backend works: " + egl_problem + "; " + e.what());
  }
}

}  // namespace lamina
