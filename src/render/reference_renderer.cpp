#include "render/reference_renderer.h"

#include "common/error.h"
#include "reference/reference.h"
#include "render/image_texture.h"

namespace lamina {

ReferenceRenderer::~ReferenceRenderer() {
  if (texture_) context_.make_current_for_teardown();
}

FrameStats ReferenceRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (!volume_ || !tf_) throw_gl("reference", "draw() before set_volume() and set_transfer_function()");
  if (params.preintegrated) throw_usage("preintegrated", "does not apply to the reference renderer");
  ReferenceParams reference;
  reference.shading = params.shading;
  reference.shading_params = params.shading_params;
  reference.mip = params.mip;
  image_ = render_reference(*volume_, *tf_, world_camera, reference);
  texture_current_ = false;
  FrameStats stats;
  stats.sample_distance = reference_step(*volume_, *tf_);
  return stats;
}

unsigned ReferenceRenderer::color_texture() const {
  if (!texture_current_ && image_.width > 0) {
    context_.make_current();
    upload_image_texture(texture_, image_);
    texture_current_ = true;
  }
  return texture_.id();
}

}  // namespace lamina
