#include "lamina/render/image_texture.h"

#include <algorithm>
#include <vector>

namespace lamina {

ImageTexture::~ImageTexture() {
  if (texture_) context_.make_current_for_teardown();
}

unsigned ImageTexture::id(const Image& image) const {
  if (!current_ && image.width > 0) {
    context_.make_current();
    if (!texture_) texture_ = create_texture();
    // GL rows run bottom to top.
    std::vector<glm::vec4> rows(image.pixels.size());
    for (int y = 0; y < image.height; ++y)
      std::copy_n(image.pixels.begin() + ptrdiff_t(size_t(y) * size_t(image.width)), image.width,
                  rows.begin() + ptrdiff_t(size_t(image.height - 1 - y) * size_t(image.width)));
    glBindTexture(GL_TEXTURE_2D, texture_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image.width, image.height, 0, GL_RGBA, GL_FLOAT, rows.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    check_gl("uploading a CPU renderer's image");
    current_ = true;
  }
  return texture_.id();
}

}  // namespace lamina
