// The OSMesa backend: Mesa's offscreen context, core profile. Rendering goes
// to framebuffer objects; the context is made current on a tiny client buffer
// because OSMesa needs one.
#include <GL/osmesa.h>

#include <array>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"

namespace lamina {

namespace {

class OsmesaContext final : public Context {
 public:
  OsmesaContext() {
    // The newest core profile first; 3.3 is the minimum the renderers need.
    for (const auto& [major, minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
      const int attributes[] = {OSMESA_FORMAT,        OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                OSMESA_ACCUM_BITS,    0,           OSMESA_PROFILE,    OSMESA_CORE_PROFILE,
                                OSMESA_CONTEXT_MAJOR_VERSION, major, OSMESA_CONTEXT_MINOR_VERSION, minor, 0};
      context_ = OSMesaCreateContextAttribs(attributes, nullptr);
      if (context_) break;
    }
    if (!context_) throw_gl("osmesa", "OSMesaCreateContextAttribs gives no 3.3+ core context");
    platform_ = "offscreen";
    try {
      make_osmesa_current();
      initialize_gl(&OSMesaGetProcAddress);
    } catch (...) {
      release();
      throw;
    }
  }
  ~OsmesaContext() override { release(); }

  void make_current() override {
    make_osmesa_current();
    bind_loader();
  }
  Backend backend() const override { return Backend::osmesa; }
  void release_current() noexcept override {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  }

 private:
  void release() {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
    context_ = nullptr;
  }
  void make_osmesa_current() {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide))
      throw_gl("osmesa", "OSMesaMakeCurrent failed");
  }

  static constexpr int kSide = 4;
  OSMesaContext context_ = nullptr;
  std::array<unsigned char, kSide * kSide * 4> buffer_{};
};

}  // namespace

std::unique_ptr<Context> create_osmesa_context() { return std::make_unique<OsmesaContext>(); }

}  // namespace lamina
