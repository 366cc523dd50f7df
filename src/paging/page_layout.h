// Paged bricks (GL-free): how a volume is cut into pages, how a pool of
// page-sized slots is laid out in a 3D texture, and where a page's voxel
// lands in it.
//
// A page is a brick of page_size^3 voxels (smaller at the volume's far
// faces) stored with `ghost` voxels copied from its neighbours on every side
// (clamped at the volume's faces, as CLAMP_TO_EDGE does), so a trilinear
// sample anywhere inside the page, and up to ghost - 1/2 voxel beyond it, reads
// only its own slot. A slot is slot_side = page_size + 2 ghost texels a side;
// the pool is slots.x * slots.y * slots.z slots side by side.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>

#include "lamina/geometry/bricks.h"

namespace lamina {

struct PageLayout {
  BrickGrid pages;        // the volume cut into pages (brick_size = page size)
  int ghost = 1;          // voxels copied from the neighbours on every side
  int slot_side = 0;      // texels per slot side: page size + 2 ghost
  glm::ivec3 slots{0};    // slots per axis in the pool texture

  int page_size() const { return pages.brick_size; }
  int64_t capacity() const { return int64_t(slots.x) * slots.y * slots.z; }
  glm::ivec3 pool_texels() const { return slots * slot_side; }
  // The pool texel of the slot's first (ghost) texel.
  glm::ivec3 slot_origin(int64_t slot) const;
  // The page's first voxel and its bricks' index (i, j, k).
  glm::ivec3 page_brick(int64_t page) const;
  glm::ivec3 page_lo(int64_t page) const { return page_brick(page) * pages.brick_size; }
  // What is added to a continuous voxel coordinate inside the page to give
  // the continuous texel coordinate in the pool (both have sample i at i + 0.5).
  glm::ivec3 texel_offset(int64_t page, int64_t slot) const { return slot_origin(slot) + ghost - page_lo(page); }
  // Bytes of one slot for texels of `texel_bytes`.
  int64_t slot_bytes(int64_t texel_bytes) const { return int64_t(slot_side) * slot_side * slot_side * texel_bytes; }
};

struct PageLayoutParams {
  int page_size = 64;
  int ghost = 1;
  int64_t max_slots = 0;        // 0: as many as there are pages
  int max_texture_side = 2048;  // GL_MAX_3D_TEXTURE_SIZE
};

// The layout for a volume of `dims` voxels: the pool holds at most
// params.max_slots slots (never more than there are pages, at least one) in
// a texture no side of which exceeds max_texture_side. Throws a GL-free
// capability error (lamina::Error) when not even one slot fits that side.
PageLayout make_page_layout(const glm::ivec3& dims, const glm::dvec3& spacing, const PageLayoutParams& params);

}  // namespace lamina
