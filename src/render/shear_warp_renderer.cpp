#include "lamina/render/shear_warp_renderer.h"

#include "lamina/common/error.h"

namespace lamina {

ShearWarpParams shear_warp_params(const RenderParams& params) {
  if (params.preintegrated) throw_usage("preintegrated", "is not available in shear-warp");
  ShearWarpParams p;
  p.slices = params.slices;
  p.sample_distance = params.sample_distance;
  p.shading = params.shading;
  p.shading_params = params.shading_params;
  p.mip = params.mip;
  p.skip_empty_space = params.skip_empty_space;
  p.early_termination = params.early_termination;
  p.memory_bytes = params.host_memory_mb * (int64_t(1) << 20);
  return p;
}

FrameStats frame_stats(const ShearWarpStats& s) {
  FrameStats stats;
  stats.sample_distance = s.sample_distance;
  stats.slices = s.slices;
  stats.samples = s.samples;
  return stats;
}

void ShearWarpRenderer::set_volume(const Volume& volume) {
  renderer_.set_volume(std::make_shared<const Volume>(volume));
  shared_ = false;
}

void ShearWarpRenderer::share_volume(std::shared_ptr<const Volume> volume) {
  renderer_.set_volume(std::move(volume));
  shared_ = true;
}

FrameStats ShearWarpRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  renderer_.render(world_camera, shear_warp_params(params), image_);
  texture_.invalidate();
  return frame_stats(renderer_.stats());
}

}  // namespace lamina
