// slice3d's options: how it holds the volume (one texture or pages, texel
// format and axes), how it skips empty space and how it ends rays early.
#pragma once

#include <cstdint>

namespace lamina {

enum class Paging { automatic, always };

// How slice3d holds 8- and 16-bit data in texture memory: in its own
// precision (R8, R16), with 8-bit data widened to R16, or as R32F of the
// same texel values (render/volume_texture.h, TexelStorage). llvmpipe
// filters R8 slowest (8-bit weights, and QUANTISE's rounding in front), and
// which of R16 and R32F is fastest depends on the CPU; wider texels take 2
// or 4 bytes a voxel, and GPUs filter R8 and R16 at full rate. Tuned by
// bench_skipping's TexelFormat benchmarks (docs/performance.md).
enum class TexelFormat {
  // On a software rasteriser (Capabilities::software_rasteriser), when the
  // whole volume fits one texture in the budget and in kWidenedTextureBytes
  // so widened: float32 on an Intel CPU (host_cpu_is_intel), else r16; in
  // every other case native. A volume too large for that pages in its own
  // precision, so that a paged frame samples exactly what one native texture
  // does (QUANTISE for R8) and a budget holds as many pages as before; only
  // a distributed part whose padded texture misses its budget pages widened
  // (float rounding, as 16-bit data pages).
  automatic,
  native,
  r16,      // 8-bit data as R16; 16-bit data stays R16
  float32,
};

// The largest texture `automatic` widens integer data into: a volume of
// 512^3 voxels as floats. Larger volumes gain the same share of a frame for
// more memory than that.
inline constexpr int64_t kWidenedTextureBytes = int64_t(512) << 20;

// How early ray termination stops the samples behind an opaque pixel.
enum class TerminationTest {
  // framebuffer_fetch where the context has GL_EXT_shader_framebuffer_fetch
  // (llvmpipe and some other Mesa drivers), else depth_marking.
  automatic,
  // Each fragment reads its pixel's composite so far, composites "under" it
  // in the shader and stops its ray at the opacity one ray through all the
  // boxes stops at. No marking passes or depth buffer, and every box is one
  // slab of all its planes, which on llvmpipe is faster than depth_marking
  // at every bench density (bench_skipping, docs/performance.md).
  framebuffer_fetch,
  // Slabs of planes_per_slab planes blended "under"; every
  // termination_interval planes a full-screen pass writes depth 0 where the
  // pixel is opaque, and the depth test rejects later fragments there.
  // Within a slab a ray stops once its box alone makes it that opaque.
  depth_marking,
};

struct Slice3dOptions {
  int brick_size = 8;               // voxels per brick side for empty-space skipping
  int planes_per_slab = 128;        // lattice planes one fragment composites (geometry/slabs.h); framebuffer_fetch: all
  TerminationTest termination_test = TerminationTest::automatic;
  int termination_interval = 128;   // depth_marking: planes between its passes (whole slabs)
  Paging paging = Paging::automatic;  // automatic: pages only what does not fit one texture in the budget
  int page_size = 64;               // voxels per page side, rounded up to a multiple of brick_size
  int64_t max_pages = 0;            // pool slots at most (0: what the texture budget holds)
  TexelFormat texel_format = TexelFormat::automatic;
  // Empty-space skipping: each fragment also drops the planes at either end
  // of its run through a box whose points lie in empty bricks (a box of the
  // brick tree may hold some, geometry/brick_tree.h), walking the brick grid
  // from both ends and leaping over the empty space about an empty brick
  // (geometry/bricks.h, empty_reach). The same image, fewer samples
  // (bench_skipping's trimming benchmarks).
  bool trim_empty_bricks = true;
  // With trim_empty_bricks, the walk steps in cells of trim_cell_size
  // voxels a side instead of bricks, dropping the planes in cells no value
  // of which shows (a cell of an empty brick shows nothing; 0, or
  // brick_size and more: bricks only), where a cell spans 2 planes or more
  // (0.5 samples per voxel at 4-voxel cells). Thin structures leave most of
  // an occupied brick transparent, and even solid ones leave their
  // surfaces' bricks partly so (bench_skipping's cell benchmarks). Not for
  // pre-integration (its slabs reach past a cell), a paged volume or a
  // distributed part (the cells' ranges need the whole volume's voxels).
  int trim_cell_size = 4;
  // On a software rasteriser, the one texture holds the volume's axes in the
  // order that puts its texel rows along the axis the view's rays move along
  // most (render/volume_texture.h, TexelAxes), laid out again when another
  // axis takes the lead. The same samples (the filter's float rounding aside);
  // a ray reads its successive samples from the cache lines it has just
  // read (bench_skipping's texel-axes benchmarks). Pages and R8 textures (whose filter rounds between
  // its lerps) keep the volume's order.
  bool view_aligned_texture = true;
};

}  // namespace lamina
