#include "render/renderer.h"

#include "common/error.h"
#include "render/reference_renderer.h"
#include "render/slice2d.h"
#include "render/slice3d.h"
#include "render/splat.h"

namespace lamina {

std::string_view to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::slice3d: return "slice3d";
    case RenderMode::slice2d: return "slice2d";
    case RenderMode::splat: return "splat";
    case RenderMode::reference: return "reference";
  }
  return "unknown";
}

RenderMode parse_render_mode(std::string_view text, const std::string& flag) {
  for (RenderMode m : {RenderMode::slice3d, RenderMode::slice2d, RenderMode::splat, RenderMode::reference})
    if (text == to_string(m)) return m;
  throw_usage(flag, "unknown mode '" + std::string(text) + "' (slice3d, slice2d, splat or reference)");
}

std::string_view to_string(FramebufferFormat format) {
  switch (format) {
    case FramebufferFormat::rgba32f: return "rgba32f";
    case FramebufferFormat::rgba16f: return "rgba16f";
    case FramebufferFormat::rgba8: return "rgba8";
  }
  return "unknown";
}

FramebufferFormat parse_framebuffer_format(std::string_view text, const std::string& flag) {
  for (FramebufferFormat f : {FramebufferFormat::rgba32f, FramebufferFormat::rgba16f, FramebufferFormat::rgba8})
    if (text == to_string(f)) return f;
  throw_usage(flag, "unknown framebuffer format '" + std::string(text) + "' (rgba32f, rgba16f or rgba8)");
}

RenderMode choose_mode(RenderMode requested, const Volume& volume, const Capabilities& caps, std::string* warning) {
  if (warning) warning->clear();
  if (requested != RenderMode::slice3d) return requested;
  const int limit = caps.max_3d_texture_size;
  const glm::ivec3 d = volume.dims;
  if (limit > 0 && d.x <= limit && d.y <= limit && d.z <= limit) return RenderMode::slice3d;
  if (warning) {
    const std::string dims = std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
    *warning = volume.source + ": " + dims +
               (limit > 0 ? " exceeds the GL 3D texture limit of " + std::to_string(limit) + " per side"
                          : " needs 3D textures, which this GL context does not offer") +
               "; rendering with slice2d";
  }
  return RenderMode::slice2d;
}

std::unique_ptr<VolumeRenderer> make_renderer(RenderMode mode, Context& context) {
  switch (mode) {
    case RenderMode::slice3d: return std::make_unique<Slice3dRenderer>(context);
    case RenderMode::slice2d: return std::make_unique<Slice2dRenderer>(context);
    case RenderMode::splat: return std::make_unique<SplatRenderer>(context);
    case RenderMode::reference: return std::make_unique<ReferenceRenderer>(context);
  }
  throw_usage("mode", std::string(to_string(mode)) + " is not in this build");
}

}  // namespace lamina
