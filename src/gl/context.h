// OpenGL contexts: one abstract Context, one implementation per backend.
//
// Every GL call in lamina goes through the glad loader, filled from the
// active backend's GetProcAddress (OSMesaGetProcAddress, eglGetProcAddress,
// glfwGetProcAddress). libOSMesa does not export most GL 4.x entry points and
// libGL would route calls to GLVND's dispatch, where they silently do nothing,
// so nothing links libGL and nothing calls a GL function by its symbol.
//
// Backends: OSMesa and EGL (headless, offscreen, render to FBOs) here; a GLFW
// window context (demos/viewer/glfw_context.cpp, so lamina_gl needs no GLFW) is a third subclass
// that calls initialize_gl(glfwGetProcAddress) once its window is current. A
// host context (adopt_current_context) is one another program made and made
// current, e.g. ParaView's render window, whichever of GLX, EGL or OSMesa it
// uses: lamina draws in it and leaves its state to the host to restore.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lamina {

enum class Backend { osmesa, egl, glfw, host };

std::string_view to_string(Backend backend);
// "osmesa", "egl", "glfw"; "auto" gives none (the default choice). Throws a usage error naming `flag`.
std::optional<Backend> parse_backend(std::string_view text, const std::string& flag);

// What the current context offers, queried once after the loader is filled.
struct Capabilities {
  int gl_major = 0;
  int gl_minor = 0;
  int max_texture_size = 0;       // 1D and 2D textures, per side
  int max_3d_texture_size = 0;    // per side
  int max_texture_buffer_size = 0;  // texels of a buffer texture
  int max_array_texture_layers = 0;
  int max_renderbuffer_size = 0;
  int max_viewport_width = 0;
  int max_viewport_height = 0;
  bool khr_debug = false;          // GL 4.3 or GL_KHR_debug: the debug message callback is installed
  bool rgba32f_renderable = false; // an RGBA32F colour attachment is framebuffer-complete
  bool rgba16f_renderable = false;
  bool software_rasteriser = false; // Mesa's llvmpipe or softpipe: textures and shaders on the CPU
  bool framebuffer_fetch = false;   // GL_EXT_shader_framebuffer_fetch: a fragment reads its pixel, in draw order

  bool at_least(int major, int minor) const { return gl_major > major || (gl_major == major && gl_minor >= minor); }
};

// Where the GPU-memory query's answer comes from (gl_free_texture_memory_kb).
enum class GpuMemoryQuery {
  driver,     // GL_NVX_gpu_memory_info, else GL_ATI_meminfo, else none (0)
  off,        // as if the driver had neither
  simulated,  // GlPaths::simulated_free_kb, as a GPU driver with one of them reports it
};

// How slice3d filters its volume's 3D texture (trilinear, SPEC 3). The
// driver's GL_LINEAR is the fast path; filtering in the shader reads the
// eight texels (texelFetch) and mixes them in float, right on any driver. A
// driver whose GL_LINEAR fails probe_linear_3d_filtering (gl/filter_probe.h)
// gets the shader's: softpipe reads a wrong texel wherever a read's eight
// texels straddle one of its 32-texel tile columns and two layers.
enum class VolumeFiltering {
  probe,   // the driver's, unless the probe finds it wrong (the default)
  driver,  // the driver's GL_LINEAR, whatever the probe says
  shader,  // in the shader, on every driver
};

std::string_view to_string(VolumeFiltering filtering);

// The optional paths lamina takes where the driver offers them. Each can be
// forced off (the memory query also simulated) so that one driver runs, and
// the tests cover, the paths another takes (docs/portable-gl.md): a typical
// desktop GPU has no framebuffer fetch, keeps 8-bit data in R8 textures and
// reports its free memory.
struct GlPaths {
  // Early ray termination by GL_EXT_shader_framebuffer_fetch where the
  // driver has it (Capabilities::framebuffer_fetch reads false when off).
  bool framebuffer_fetch = true;
  // On a software rasteriser, integer data widened into R16 or R32F
  // textures and the texture laid out along the view (render/slice3d.h):
  // off, a software rasteriser takes a GPU's texture paths.
  bool software_texels = true;
  GpuMemoryQuery gpu_memory = GpuMemoryQuery::driver;
  int64_t simulated_free_kb = 0;  // with GpuMemoryQuery::simulated
  VolumeFiltering volume_filtering = VolumeFiltering::probe;
};

// "driver", "off" or a free memory in MB to simulate; throws a usage error naming `flag`.
void parse_gpu_memory_query(std::string_view text, const std::string& flag, GlPaths& paths);
// "probe", "driver" or "shader"; throws a usage error naming `flag`.
VolumeFiltering parse_volume_filtering(std::string_view text, const std::string& flag);

// The address of a GL function by name: the signature every backend's
// GetProcAddress has (OSMesaGetProcAddress, eglGetProcAddress, glfwGetProcAddress).
using GlProcLoader = void (*(*)(const char* name))();

class Context {
 public:
  virtual ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Makes this context current on the calling thread and points the loader at
  // its backend (reloaded only when the previous current context used another one).
  virtual void make_current() = 0;
  virtual Backend backend() const = 0;
  // Leaves the calling thread with no current context if this one is
  // current there, so that another thread may make it current (EGL refuses
  // a context current on another thread).
  virtual void release_current() noexcept {}

  // Which display or device the backend chose, e.g. "device 0 (software)", "surfaceless".
  const std::string& platform() const { return platform_; }
  const std::string& gl_renderer() const { return renderer_; }
  const std::string& gl_vendor() const { return vendor_; }
  const std::string& gl_version() const { return version_; }
  const Capabilities& capabilities() const { return capabilities_; }
  // The optional paths this context lets the renderers take; set them before
  // making renderers (a renderer decides its paths when it is made).
  const GlPaths& paths() const { return paths_; }
  void set_paths(const GlPaths& paths);
  // Whether slice3d filters its volume in the shader (GlPaths::volume_filtering);
  // the probe runs once per context, the first time it decides, with the
  // context current.
  bool shader_filtering() const;

  // High-severity messages (errors) the KHR_debug callback received since the
  // last call, each on one line; empty without KHR_debug.
  std::vector<std::string> take_debug_errors();

  // For destructors of objects owning GL names: makes the context current so
  // they are deleted in it; a context that cannot be made current has lost
  // its objects already, so failure is ignored.
  void make_current_for_teardown() noexcept;

  // Blocks until every GL command issued so far has completed (glFinish):
  // llvmpipe and GPUs alike run draws asynchronously, so a frame's wall time
  // is only its cost when the timer stops after this.
  void finish();

 protected:
  Context() = default;
  // Called by a backend once its context is current: fills the loader from
  // `loader`, checks for GL 3.3 core, reads the strings and capabilities and
  // installs the debug callback. Throws a GL error when any of it fails.
  // A host's context keeps its own debug output: `debug_callback` false
  // installs none (khr_debug stays false).
  void initialize_gl(GlProcLoader loader, bool debug_callback = true);
  // Called by make_current() of a backend after its own MakeCurrent succeeded.
  void bind_loader();

  std::string platform_;

 private:
  friend struct DebugSink;
  GlProcLoader loader_ = nullptr;
  std::string renderer_, vendor_, version_;
  Capabilities capabilities_;
  bool driver_framebuffer_fetch_ = false;  // what the driver offers, whatever paths_ say
  GlPaths paths_;
  mutable std::optional<bool> driver_filters_exactly_;  // probe_linear_3d_filtering's verdict, once run
  std::vector<std::string> debug_errors_;
};

// The context made current last (by make_current() or creation), or null.
Context* current_context();

// An offscreen context of `backend`; with none, EGL where it works, else
// OSMesa. Throws a GL error naming the backend and why it failed (for the
// default choice, why both failed). The context is current when returned.
std::unique_ptr<Context> create_offscreen_context(std::optional<Backend> backend = std::nullopt);

// The context current on the calling thread, made by the host program
// (GLX, EGL or OSMesa, found in that order), as a Context whose
// make_current() only points the loader at it: the host keeps making it
// current. Throws a GL error when no context is current or it is not 3.3+ core.
std::unique_ptr<Context> adopt_current_context();

// The backends' own constructors (each throws a GL error when it cannot make a 3.3+ core context).
std::unique_ptr<Context> create_osmesa_context();
std::unique_ptr<Context> create_egl_context();

}  // namespace lamina
