// What one slice3d frame draws, planned before any GL call (plan_frame),
// and the boxes it draws; shared by the renderer's parts.
#pragma once

#include <cstdint>

#include "lamina/render/slice3d/renderer.h"
#include "lamina/render/slice3d/slab_geometry.h"

namespace lamina {

// Entries of a pre-integration table: its memory is size^2, and 8-bit data
// needs no more than its 256 stored values; wider data is resampled to this.
inline constexpr int kPreintegrationTableSize = 1024;

// Texture coordinate of a data value x in a table of `size` entries over
// `range`: x * map.x + map.y puts entry e at (e + 0.5) / size.
inline glm::dvec2 table_coordinate_map(const ValueRange& range, int size) {
  const double width = range.width();
  const double scale = width > 0 ? (size - 1) / (width * size) : 0.0;
  return {scale, 0.5 / size - range.min * scale};
}

// What one frame draws, planned before any GL call.
struct Slice3dRenderer::FramePlan {
  Camera camera;             // in the volume's frame
  double d = 0;              // sample distance
  SliceFrame frame;
  int width = 0;
  int height = 0;
  bool front_to_back = false;  // early termination: "under" front to back, else "over" back to front
  bool fetch_termination = false;  // front to back through framebuffer fetch (TerminationTest)
  bool skip = false;           // empty-space skipping
  double widest = 1;           // 1 / cos of the widest ray's angle to the view
  int64_t texture_budget = 0;  // bytes the volume's textures may take
  SlabLayout layout;
};

// A box drawn: a leaf of the brick tree (or the whole volume), inside one page when paged.
struct Slice3dRenderer::DrawBox {
  Box box;
  int64_t page = -1;             // -1: the one-texture path
  glm::vec3 texel_offset{0.0f};  // the page's slot in the pool (page_layout.h)
};

// The ghost voxels a frame samples beyond its boxes (slice3d_ghost_voxels).
int ghost_voxels(const glm::dvec3& spacing, double d, double widest, const RenderParams& params);

// The uniforms of one grid a TRIM walk steps through: its flags, the scale
// from the volume frame to block coordinates, its size.
struct BlockGridUniforms {
  const char* flags;
  const char* scale;
  const char* size;
};
void bind_block_grid(const Program& p, int unit, const Texture& flags, const BrickGrid& grid,
                     const BlockGridUniforms& names);

}  // namespace lamina
