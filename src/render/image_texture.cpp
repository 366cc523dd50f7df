#include "render/image_texture.h"

#include <algorithm>
#include <vector>

namespace lamina {

void upload_image_texture(Texture& texture, const Image& image) {
  if (!texture) texture = create_texture();
  // GL rows run bottom to top.
  std::vector<glm::vec4> rows(image.pixels.size());
  for (int y = 0; y < image.height; ++y)
    std::copy_n(image.pixels.begin() + ptrdiff_t(size_t(y) * size_t(image.width)), image.width,
                rows.begin() + ptrdiff_t(size_t(image.height - 1 - y) * size_t(image.width)));
  glBindTexture(GL_TEXTURE_2D, texture.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image.width, image.height, 0, GL_RGBA, GL_FLOAT, rows.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  check_gl("uploading a CPU renderer's image");
}

}  // namespace lamina
