// Bricks for empty-space skipping (GL-free): the volume's voxels cut into
// cubes of brick_size^3, the granularity at which empty space is skipped; the
// value range each brick can show, so a transfer function can tell which are
// transparent; and boxes of whole bricks in the volume's frame. What is drawn
// for the bricks kept (rows of bricks, their slab polygons and their order)
// is geometry/slabs.h's.
#pragma once

#include <cstdint>
#include <glm/ext/vector_int3_sized.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/geometry/box.h"

namespace lamina {

struct BrickGrid {
  glm::ivec3 dims{0};          // voxels per axis
  glm::dvec3 spacing{1.0};     // world units per voxel
  int brick_size = 16;         // voxels per brick side
  glm::ivec3 bricks{0};        // bricks per axis: ceil(dims / brick_size)

  int64_t count() const { return int64_t(bricks.x) * bricks.y * bricks.z; }
  int64_t index(int i, int j, int k) const { return i + int64_t(bricks.x) * (j + int64_t(bricks.y) * k); }
  // Grid line i along `axis` (0 <= i <= bricks[axis]) in the volume's frame;
  // the last brick ends at the volume's face.
  double line(int axis, int i) const;
  glm::dvec3 node(int i, int j, int k) const { return {line(0, i), line(1, j), line(2, k)}; }
};

// The grid of a volume with `dims` voxels of `spacing`; brick_size >= 1.
BrickGrid make_brick_grid(const glm::ivec3& dims, const glm::dvec3& spacing, int brick_size);

// The values a brick's box can show under trilinear filtering: the range of
// the voxels whose cells touch it, i.e. its own voxels and one more on every
// side (clamped at the volume's faces, as CLAMP_TO_EDGE does).
struct BrickRange {
  float lo = 0;
  float hi = 0;
};

// One range per brick, indexed by BrickGrid::index; `values` holds the
// volume's data values, x fastest (dims.x * dims.y * dims.z of them).
std::vector<BrickRange> brick_ranges(const BrickGrid& grid, const std::vector<float>& values);

// Each brick's range joined with those of the neighbours at offsets
// [reach_lo, reach_hi] per axis (each within -1..1): the values a straight
// segment starting in the brick, no longer than a brick's smallest side and
// heading that way, can meet (pre-integrated slabs reach into the next brick).
std::vector<BrickRange> dilate_brick_ranges(const BrickGrid& grid, const std::vector<BrickRange>& ranges,
                                            const glm::ivec3& reach_lo, const glm::ivec3& reach_hi);

// How far empty space reaches around each block of `grid` (flags: one per
// block, BrickGrid::index; non-zero where the block is drawn), for a ray that
// leaps through it (distance-field skipping, Sramek and Kaufman 2000): 0 for
// a drawn block; r >= 1 for an empty one, r its chessboard distance to the
// nearest drawn block (at most kMostEmptyReach), so every block within r - 1
// of it, the cube of 2 r - 1 blocks about it, is empty. Blocks past the grid
// count as empty. A grid of more than kMostReachBlocks blocks gets r = 1 for
// every empty block (a walk block by block): the transform's cost grows with
// the block count and slice3d rebuilds it whenever the bricks drawn change,
// so the cap bounds the stall of a transfer-function edit.
constexpr int kMostEmptyReach = 255;
constexpr int64_t kMostReachBlocks = int64_t(1) << 21;
std::vector<uint8_t> empty_reach(const BrickGrid& grid, const std::vector<uint8_t>& flags);

// A box of whole bricks: [lo, hi) in brick indices.
struct BrickBox {
  glm::ivec3 lo{0};
  glm::ivec3 hi{0};
};

// The box in the volume's frame.
Box brick_box_bounds(const BrickGrid& grid, const BrickBox& box);
// Bricks in the box (0 when it is empty on any axis), and whether it holds brick b.
int64_t brick_count(const BrickBox& box);
bool contains(const BrickBox& box, const glm::ivec3& b);

}  // namespace lamina
