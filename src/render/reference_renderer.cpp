#include "lamina/render/reference_renderer.h"

#include <algorithm>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"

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
    if (!texture_) texture_ = create_texture();
    // GL rows run bottom to top.
    std::vector<glm::vec4> rows(image_.pixels.size());
    for (int y = 0; y < image_.height; ++y)
      std::copy_n(image_.pixels.begin() + ptrdiff_t(size_t(y) * size_t(image_.width)), image_.width,
                  rows.begin() + ptrdiff_t(size_t(image_.height - 1 - y) * size_t(image_.width)));
    glBindTexture(GL_TEXTURE_2D, texture_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image_.width, image_.height, 0, GL_RGBA, GL_FLOAT, rows.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    check_gl("uploading the reference image");
    texture_current_ = true;
  }
  return texture_.id();
}

}  // namespace lamina
