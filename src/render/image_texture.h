// A CPU renderer's image as a GL texture, for a viewer that draws it on screen.
#pragma once

#include "gl/resources.h"
#include "image/image.h"

namespace lamina {

// Uploads `image` into `texture` (created on first use) as a GL_TEXTURE_2D
// of RGBA32F, rows bottom to top as GL stores them, sampled nearest. The
// context must be current.
void upload_image_texture(Texture& texture, const Image& image);

}  // namespace lamina
