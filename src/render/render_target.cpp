#include "lamina/render/render_target.h"

#include <algorithm>
#include <string>
#include <vector>

#include "lamina/common/error.h"

namespace lamina {

GLenum internal_format(FramebufferFormat format) {
  switch (format) {
    case FramebufferFormat::rgba32f: return GL_RGBA32F;
    case FramebufferFormat::rgba16f: return GL_RGBA16F;
    case FramebufferFormat::rgba8: return GL_RGBA8;
  }
  return GL_RGBA32F;
}

void RenderTarget::begin_frame(const Capabilities& caps, int width, int height, FramebufferFormat format) {
  if (width <= 0 || height <= 0 || width > caps.max_texture_size || height > caps.max_texture_size ||
      width > caps.max_viewport_width || height > caps.max_viewport_height)
    throw_gl("framebuffer", std::to_string(width) + "x" + std::to_string(height) + " is outside the GL limit of " +
                                std::to_string(std::min(caps.max_texture_size, caps.max_viewport_width)) + "x" +
                                std::to_string(std::min(caps.max_texture_size, caps.max_viewport_height)));
  if (!color_ || width != width_ || height != height_ || format != format_) {
    framebuffer_.reset();
    color_ = create_texture();
    glBindTexture(GL_TEXTURE_2D, color_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal_format(format)), width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
    glBindTexture(GL_TEXTURE_2D, 0);
    check_gl("allocating the " + std::string(to_string(format)) + " colour target");
    framebuffer_ = create_framebuffer(color_, std::string(to_string(format)) + " colour target");
    width_ = width;
    height_ = height;
    format_ = format;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  glViewport(0, 0, width_, height_);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
}

Image RenderTarget::read_image() const {
  Image image(width_, height_);
  if (!framebuffer_) return image;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  std::vector<glm::vec4> rows(image.pixels.size());
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, rows.data());
  check_gl("reading the colour target back");
  // GL's row 0 is the bottom; the Image's is the top.
  for (int y = 0; y < height_; ++y)
    std::copy_n(rows.begin() + ptrdiff_t(size_t(height_ - 1 - y) * size_t(width_)), width_,
                image.pixels.begin() + ptrdiff_t(size_t(y) * size_t(width_)));
  return image;
}

}  // namespace lamina
