// Which samples of the volume each rank reads (GL- and MPI-free).
//
// A rank never reads the whole volume: the brick-range pass is split by
// z-layers of bricks (brick_layer_share), each rank reading whole x-y slices
// of its layers and the one-voxel border the ranges need; after the
// decomposition it reads its box's voxels and the ghost voxels around them
// (owned_region). copy_region takes a region out of a volume touching only
// its bytes, so a volume whose voxels are a memory-mapped view of the file
// reads only those.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>

#include "geometry/bricks.h"
#include "volume/volume.h"

namespace lamina {

// Samples [first, first + dims) of the volume.
struct VoxelRegion {
  glm::ivec3 first{0};
  glm::ivec3 dims{0};
  int64_t count() const { return dims.x > 0 && dims.y > 0 && dims.z > 0 ? int64_t(dims.x) * dims.y * dims.z : 0; }
  bool empty() const { return count() == 0; }
};

// The z-layers of bricks [lo, hi) whose ranges rank `rank` of `ranks`
// computes: consecutive shares as equal as whole layers allow, rank 0's
// never empty (it starts at sample 0, where a .pvti's geometry is read).
// With more ranks than layers the last ranks have none.
struct LayerShare {
  int lo = 0;
  int hi = 0;
};
LayerShare brick_layer_share(const BrickGrid& grid, int rank, int ranks);
// The samples the share's ranges need (paging/page_fill.h, brick_layer_slices).
VoxelRegion layer_share_region(const BrickGrid& grid, const LayerShare& share);
// The samples a rank owning `box` samples: its bricks' voxels and `ghost`
// more on every side, clamped to the volume (empty for an empty box).
VoxelRegion owned_region(const BrickGrid& grid, const BrickBox& box, int ghost);

// The samples of `region` as a volume of their own: the type, rescale and
// axes of `volume`, its box where they sit in it. Reads only their bytes.
Volume copy_region(const Volume& volume, const VoxelRegion& region);

}  // namespace lamina
