#include "lamina/render/page_pool.h"

#include <algorithm>
#include <string>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/volume_texture.h"

namespace lamina {

namespace {

Texture allocate_pool_texture(const glm::ivec3& texels, GLenum internal_format, GLenum type) {
  Texture t = create_texture();
  glBindTexture(GL_TEXTURE_3D, t.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glTexImage3D(GL_TEXTURE_3D, 0, GLint(internal_format), texels.x, texels.y, texels.z, 0, GL_RED, type, nullptr);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("allocating the page pool (" + std::to_string(texels.x) + "x" + std::to_string(texels.y) + "x" +
           std::to_string(texels.z) + " texels)");
  return t;
}

bool has_extension(const char* name) {
  GLint count = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const auto* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
    if (e && std::string(e) == name) return true;
  }
  return false;
}

}  // namespace

int64_t gl_free_texture_memory_kb() {
  if (const Context* context = current_context()) {
    if (context->paths().gpu_memory == GpuMemoryQuery::off) return 0;
    if (context->paths().gpu_memory == GpuMemoryQuery::simulated) return context->paths().simulated_free_kb;
  }
  // The extensions' enums, which glad's core profile does not define.
  constexpr GLenum kNvxCurrentAvailableKb = 0x9049, kAtiTextureFreeMemory = 0x87FC;
  GLint kb[4] = {0, 0, 0, 0};
  if (has_extension("GL_NVX_gpu_memory_info")) glGetIntegerv(kNvxCurrentAvailableKb, kb);
  else if (has_extension("GL_ATI_meminfo")) glGetIntegerv(kAtiTextureFreeMemory, kb);
  glGetError();  // a driver that names the extension but refuses the query leaves an error behind
  return std::max<int64_t>(kb[0], 0);
}

PagePool::PagePool(const Volume& volume, const PageLayout& layout, TexelStorage storage)
    : layout_(layout), table_(layout.capacity()) {
  const VolumeTexels format = volume_texel_format(volume, storage);
  internal_format_ = format.internal_format;
  texel_type_ = format.type;
  texel_bytes_ = format.texel_bytes;
  texture_texel_bytes_ = format.texture_texel_bytes;
  value_scale_ = format.value_scale;
  value_offset_ = format.value_offset;
  values_ = allocate_pool_texture(layout.pool_texels(), internal_format_, texel_type_);
}

int64_t PagePool::texture_bytes() const {
  return layout_.capacity() * layout_.slot_bytes(int64_t(texture_texel_bytes_));
}

int64_t PagePool::place(const Volume& volume, int64_t page, uint64_t stamp, const glm::ivec3& first) {
  const auto placement = table_.place(page, stamp);
  if (!placement) return -1;
  if (placement->upload) {
    fill(volume, page, placement->slot, first);
    ++uploads;
  }
  return placement->slot;
}

void PagePool::fill(const Volume& volume, int64_t page, int64_t slot, const glm::ivec3& first) {
  const int side = layout_.slot_side;
  const glm::ivec3 lo = layout_.page_lo(page) - layout_.ghost - first, at = layout_.slot_origin(slot), size(side);
  const size_t texels = size_t(side) * side * side;
  scratch_.resize(texels * texel_bytes_);
  fill_block_texels(volume, lo, size, scratch_.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glBindTexture(GL_TEXTURE_3D, values_.id());
  glTexSubImage3D(GL_TEXTURE_3D, 0, at.x, at.y, at.z, side, side, side, GL_RED, texel_type_, scratch_.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("uploading a page of " + volume.source);
}

}  // namespace lamina
