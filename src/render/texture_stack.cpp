#include "lamina/render/texture_stack.h"

#include <algorithm>
#include <string>

#include "lamina/common/error.h"
#include "lamina/render/volume_texture.h"

namespace lamina {

namespace {

// How a stack's texels are stored in GL.
struct TexelFormat {
  GLenum internal_format = GL_R8;
  GLenum format = GL_RED;
  GLenum type = GL_UNSIGNED_BYTE;
  size_t texel_bytes = 1;
};

std::string dims_text(const glm::ivec3& d) {
  return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

// Uploads `texels` (dims samples, x fastest, `format.texel_bytes` each) as
// the chunks of the stack along `axis`.
TextureStack upload_stack(const Volume& volume, const uint8_t* texels, const TexelFormat& format, int axis,
                          const Capabilities& caps) {
  const glm::ivec3 dims = volume.dims;
  const glm::ivec2 uv = layer_axes(axis);
  TextureStack stack;
  stack.axis = axis;
  stack.layer_size = {dims[uv.x], dims[uv.y]};
  stack.layers = dims[axis];
  if (stack.layer_size.x > caps.max_texture_size || stack.layer_size.y > caps.max_texture_size)
    throw_gl(volume.source, dims_text(dims) + ": a " + std::to_string(stack.layer_size.x) + "x" +
                                std::to_string(stack.layer_size.y) + " slice exceeds the GL 2D texture limit of " +
                                std::to_string(caps.max_texture_size) + " per side");
  const int max_layers = std::max(caps.max_array_texture_layers, 2);
  const size_t n = format.texel_bytes;
  const int64_t strides[3] = {1, dims.x, int64_t(dims.x) * dims.y};
  const size_t layer_texels = size_t(stack.layer_size.x) * size_t(stack.layer_size.y);
  std::vector<uint8_t> buffer;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (const LayerRange& range : stack_chunks(stack.layers, max_layers)) {
    // Layer l, row r, column c of the chunk is sample (l along axis, c along u, r along v).
    buffer.resize(layer_texels * size_t(range.count) * n);
    uint8_t* out = buffer.data();
    for (int l = range.first; l < range.first + range.count; ++l)
      for (int r = 0; r < stack.layer_size.y; ++r)
        for (int c = 0; c < stack.layer_size.x; ++c, out += n) {
          const int64_t index = l * strides[axis] + r * strides[uv.y] + c * strides[uv.x];
          std::copy_n(texels + size_t(index) * n, n, out);
        }
    StackChunk chunk;
    chunk.layers = range;
    chunk.texture = create_texture();
    glBindTexture(GL_TEXTURE_2D_ARRAY, chunk.texture.id());
    set_texture_sampling(GL_TEXTURE_2D_ARRAY, GL_LINEAR);
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GLint(format.internal_format), stack.layer_size.x, stack.layer_size.y,
                 range.count, 0, format.format, format.type, buffer.data());
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    stack.bytes += int64_t(buffer.size());
    stack.chunks.push_back(std::move(chunk));
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  check_gl("uploading the " + std::string(1, "xyz"[axis]) + " slice stack of " + volume.source);
  return stack;
}

}  // namespace

glm::ivec2 layer_axes(int axis) {
  switch (axis) {
    case 0: return {1, 2};
    case 1: return {0, 2};
    default: return {0, 1};
  }
}

std::vector<LayerRange> stack_chunks(int layers, int max_layers) {
  std::vector<LayerRange> chunks;
  if (layers <= 0) return chunks;
  const int step = std::max(max_layers, 2) - 1;
  for (int first = 0;; first += step) {
    const int count = std::min(step + 1, layers - first);
    chunks.push_back({first, count});
    if (first + count >= layers) break;
  }
  return chunks;
}

int TextureStack::chunk_of(int layer) const {
  if (chunks.size() <= 1) return 0;
  const int step = chunks[0].layers.count - 1;
  const int l = std::clamp(layer, 0, layers - 1);
  return std::min(l / step, int(chunks.size()) - 1);
}

TextureStack upload_volume_stack(const Volume& volume, int axis, const Capabilities& caps) {
  const VolumeTexels texels = encode_volume_texels(volume);
  TextureStack stack =
      upload_stack(volume, texels.data(), {texels.internal_format, GL_RED, texels.type, texels.texel_bytes}, axis, caps);
  stack.value_scale = texels.value_scale;
  stack.value_offset = texels.value_offset;
  return stack;
}

TextureStack upload_gradient_stack(const Volume& volume, const std::vector<glm::vec3>& gradients, int axis,
                                   const Capabilities& caps) {
  if (gradients.size() != size_t(volume.voxel_count()))
    throw_bad_input(volume.source, "gradient buffer does not match its dimensions");
  return upload_stack(volume, reinterpret_cast<const uint8_t*>(gradients.data()),
                      {GL_RGB32F, GL_RGB, GL_FLOAT, sizeof(glm::vec3)}, axis, caps);
}

}  // namespace lamina
