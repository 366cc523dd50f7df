// The colour target a GL renderer composites into: a 2D texture of the
// camera's size in the chosen precision, attached to a framebuffer.
#pragma once

#include "lamina/gl/resources.h"
#include "lamina/image/image.h"
#include "lamina/render/renderer.h"

namespace lamina {

GLenum internal_format(FramebufferFormat format);

class RenderTarget {
 public:
  // Makes the target width x height in `format` (a no-op when it already is),
  // binds its framebuffer and viewport and clears it to transparent black.
  // Throws a GL error when the size exceeds the context's limits or the
  // format is not renderable.
  void begin_frame(const Capabilities& caps, int width, int height, FramebufferFormat format);
  // The frame as float RGBA, row 0 at the top.
  Image read_image() const;

  GLuint color_texture() const { return color_.id(); }
  GLuint framebuffer() const { return framebuffer_.id(); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Texture color_;
  Framebuffer framebuffer_;
  int width_ = 0;
  int height_ = 0;
  FramebufferFormat format_ = FramebufferFormat::rgba32f;
};

}  // namespace lamina
