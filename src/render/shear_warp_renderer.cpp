#include "render/shear_warp_renderer.h"

#include "common/error.h"
#include "render/image_texture.h"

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

ShearWarpRenderer::~ShearWarpRenderer() {
  if (texture_) context_.make_current_for_teardown();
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
  image_ = renderer_.render(world_camera, shear_warp_params(params));
  texture_current_ = false;
  return frame_stats(renderer_.stats());
}

unsigned ShearWarpRenderer::color_texture() const {
  if (!texture_current_ && image_.width > 0) {
    context_.make_current();
    upload_image_texture(texture_, image_);
    texture_current_ = true;
  }
  return texture_.id();
}

}  // namespace lamina
