// The page pool: paging/page_layout.h's slots as one 3D texture of the
// volume's texel format (render/volume_texture.h); paging/page_table.h
// decides which page each slot holds. Slots are filled from the volume's voxels when a page
// is placed that is not resident.
#pragma once

#include <cstdint>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/paging/page_layout.h"
#include "lamina/paging/page_table.h"
#include "lamina/render/volume_texture.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Free texture memory the GL reports (GL_NVX_gpu_memory_info,
// GL_ATI_meminfo), in KiB; 0 where it reports none (llvmpipe). The current
// context's GlPaths may turn the query off or simulate its answer.
int64_t gl_free_texture_memory_kb();

class PagePool {
 public:
  // Allocates the textures (throws a GL error when they do not fit);
  // `storage`: volume_texel_format's.
  PagePool(const Volume& volume, const PageLayout& layout, TexelStorage storage = TexelStorage::native);

  const PageLayout& layout() const { return layout_; }
  const Texture& values() const { return values_; }
  double value_scale() const { return value_scale_; }
  double value_offset() const { return value_offset_; }
  GLenum internal_format() const { return internal_format_; }
  int64_t texture_bytes() const;
  int64_t resident() const { return table_.resident(); }
  bool holds(int64_t page) const { return table_.slot_of(page) >= 0; }

  // The slot of `page` for the batch `stamp` (stamps start at 1 and grow),
  // filled from `volume` when the page was not resident; -1 when every slot
  // is already placed in this batch. `uploads` counts the slots filled.
  // `volume` may be a part of the whole whose sample 0 is the whole's
  // sample `first` (distributed rendering): texels beyond it are clamped to
  // it, so the part must hold what the drawn boxes sample.
  int64_t place(const Volume& volume, int64_t page, uint64_t stamp, const glm::ivec3& first = glm::ivec3(0));
  int64_t uploads = 0;

 private:
  void fill(const Volume& volume, int64_t page, int64_t slot, const glm::ivec3& first);

  PageLayout layout_;
  PageTable table_;
  Texture values_;
  GLenum internal_format_ = 0;
  GLenum texel_type_ = 0;
  size_t texel_bytes_ = 0;          // as uploaded
  size_t texture_texel_bytes_ = 0;  // in texture memory
  double value_scale_ = 1;
  double value_offset_ = 0;
  std::vector<uint8_t> scratch_;
};

}  // namespace lamina
