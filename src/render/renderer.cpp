#include "lamina/render/renderer.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/error.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/page_pool.h"
#include "lamina/render/reference_renderer.h"
#include "lamina/render/shear_warp_renderer.h"
#include "lamina/render/slice2d.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/render/splat.h"

namespace lamina {

std::string_view to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::slice3d: return "slice3d";
    case RenderMode::slice2d: return "slice2d";
    case RenderMode::splat: return "splat";
    case RenderMode::reference: return "reference";
    case RenderMode::shear_warp: return "shear-warp";
  }
  return "unknown";
}

RenderMode parse_render_mode(std::string_view text, const std::string& flag) {
  for (RenderMode m : {RenderMode::slice3d, RenderMode::slice2d, RenderMode::splat, RenderMode::reference,
                       RenderMode::shear_warp})
    if (text == to_string(m)) return m;
  throw_usage(flag, "unknown mode '" + std::string(text) + "' (slice3d, slice2d, splat, reference or shear-warp)");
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

void check_render_params(RenderMode mode, const RenderParams& r) {
  if (r.slices < 0) throw_usage("slices", "must be >= 1 (0: the default)");
  if (!(r.sample_distance >= 0) || !std::isfinite(r.sample_distance))
    throw_usage("sample_distance", "must be > 0 (0: the default)");
  if (r.slices > 0 && r.sample_distance > 0) throw_usage("slices", "give either slices or sample_distance, not both");
  if (r.shading && r.mip) throw_usage("shading", "cannot be combined with mip");
  if (r.preintegrated && r.mip) throw_usage("preintegrated", "cannot be combined with mip");
  if (mode == RenderMode::slice2d && r.preintegrated) throw_usage("preintegrated", "is not available in slice2d");
  if (mode == RenderMode::shear_warp && r.preintegrated) throw_usage("preintegrated", "is not available in shear-warp");
  if (mode == RenderMode::splat)
    for (auto [on, name] : {std::pair{r.mip, "mip"}, {r.shading, "shading"}, {r.preintegrated, "preintegrated"}})
      if (on) throw_usage(name, "is not available in splat mode");
}

int64_t frame_texture_budget(const RenderParams& params) {
  return texture_budget_bytes(
      {params.texture_budget_mb, gl_free_texture_memory_kb(), physical_memory_bytes(), params.host_memory_mb});
}

void check_mode_holds(RenderMode mode, const Volume& volume, const Capabilities& caps, int64_t texture_budget) {
  if (mode != RenderMode::slice3d) require_voxels_in_memory(volume, "mode " + std::string(to_string(mode)));
  if (mode != RenderMode::slice2d && mode != RenderMode::splat) return;
  const glm::ivec3 d = volume.dims;
  const std::string size = std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z) + " " +
                           std::string(to_string(volume.type));
  const std::string name(to_string(mode));
  auto mib = [](int64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; };
  const int64_t voxels = volume.voxel_count();
  if (mode == RenderMode::slice2d) {
    // Every view direction needs its stack, so every slice: the longest side must fit.
    if (std::max({d.x, d.y, d.z}) > caps.max_texture_size)
      throw_bad_input(volume.source, "slice2d cannot hold " + size + ": its slices exceed the GL 2D texture limit of " +
                                         std::to_string(caps.max_texture_size) + " per side (slice3d pages it)");
    const int64_t bytes = 3 * voxels * int64_t(texel_bytes(volume.type));
    if (bytes > texture_budget)
      throw_bad_input(volume.source, "slice2d cannot hold " + size + ": its three slice stacks take " + mib(bytes) +
                                         ", beyond the texture budget of " + mib(texture_budget) +
                                         " (slice3d pages it, or raise the texture budget)");
  } else {
    const int64_t bytes = 4 * voxels;
    if (bytes > texture_budget)
      throw_bad_input(volume.source, "splat cannot hold " + size + ": its float copy takes " + mib(bytes) +
                                         ", beyond the memory budget of " + mib(texture_budget) +
                                         " (slice3d pages it, or raise the texture budget)");
  }
}

HostMemoryParams host_memory_needs(RenderMode mode, const Volume& volume, const RenderParams& params,
                                   bool textures_in_host, int64_t texture_budget) {
  HostMemoryParams needs;
  needs.memory_mb = params.host_memory_mb;
  needs.textures_in_host = textures_in_host;
  needs.texture_bytes = texture_budget;
  needs.gpu_memory_given = params.texture_budget_mb > 0;
  const int64_t voxels = volume.voxel_count(), texel = int64_t(texel_bytes(volume.type));
  needs.in_core_bytes = volume.voxels.mapping() ? 0 : int64_t(volume.voxels.size());
  if (mode == RenderMode::slice3d) {
    const int64_t side = 64 + 2 * 2;  // a page slot with the shading ghosts
    needs.min_texture_bytes = side * side * side * texel;
  } else if (mode == RenderMode::slice2d) {
    if (textures_in_host) needs.in_core_bytes += 3 * voxels * texel;
  } else if (mode == RenderMode::shear_warp) {
    needs.in_core_bytes += 4 * voxels;  // the float copy lamina's brick ranges are found on, then freed
  } else {
    needs.in_core_bytes += 4 * voxels;
  }
  return needs;
}

std::unique_ptr<VolumeRenderer> make_renderer(RenderMode mode, Context& context) {
  switch (mode) {
    case RenderMode::slice3d: return std::make_unique<Slice3dRenderer>(context);
    case RenderMode::slice2d: return std::make_unique<Slice2dRenderer>(context);
    case RenderMode::splat: return std::make_unique<SplatRenderer>(context);
    case RenderMode::reference: return std::make_unique<ReferenceRenderer>(context);
    case RenderMode::shear_warp: return std::make_unique<ShearWarpRenderer>(context);
  }
  throw_usage("mode", std::string(to_string(mode)) + " is not in this build");
}

}  // namespace lamina
