// A CPU renderer's image as a GL texture, for a viewer that draws it on screen.
#pragma once

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/image/image.h"

namespace lamina {

// The colour texture of the last image a CPU renderer made: a GL_TEXTURE_2D
// of RGBA32F, rows bottom to top as GL stores them, sampled nearest,
// uploaded on the first request after each new image.
class ImageTexture {
 public:
  explicit ImageTexture(Context& context) : context_(context) {}
  ~ImageTexture();
  ImageTexture(const ImageTexture&) = delete;
  ImageTexture& operator=(const ImageTexture&) = delete;

  // A new image was made: the next id() uploads it.
  void invalidate() { current_ = false; }
  // The texture holding `image` (0 before any image).
  unsigned id(const Image& image) const;

 private:
  Context& context_;
  mutable Texture texture_;
  mutable bool current_ = false;
};

}  // namespace lamina
