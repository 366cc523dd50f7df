#include "lamina/render/reference_renderer.h"

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"

namespace lamina {

FrameStats ReferenceRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (!volume_ || !tf_) throw_gl("reference", "draw() before set_volume() and set_transfer_function()");
  if (params.preintegrated) throw_usage("preintegrated", "does not apply to the reference renderer");
  ReferenceParams reference;
  reference.shading = params.shading;
  reference.shading_params = params.shading_params;
  reference.mip = params.mip;
  image_ = render_reference(*volume_, *tf_, world_camera, reference);
  texture_.invalidate();
  FrameStats stats;
  stats.sample_distance = reference_step(*volume_, *tf_);
  return stats;
}

}  // namespace lamina
