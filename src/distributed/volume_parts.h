// Which samples of the volume each rank reads (GL- and MPI-free).
//
// A rank never reads the whole volume: the brick-range pass is split among
// the ranks, each reading a share of the samples that no other reads (its
// z-layers of bricks, brick_layer_share, or for a .pvti its piece files,
// pvti_piece_share) and widening every brick's range by them
// (paging/page_fill.h, add_to_brick_ranges), so that the minimum and maximum
// over the ranks are the whole pass's ranges; after the decomposition it
// reads its box's voxels and the ghost voxels around them (owned_region). copy_region takes a region out of a volume touching only
// its bytes, so a volume whose voxels are a memory-mapped view of the file
// reads only those.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/geometry/bricks.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Samples [first, first + dims) of the volume.
struct VoxelRegion {
  glm::ivec3 first{0};
  glm::ivec3 dims{0};
  int64_t count() const { return dims.x > 0 && dims.y > 0 && dims.z > 0 ? int64_t(dims.x) * dims.y * dims.z : 0; }
  bool empty() const { return count() == 0; }
};

// The z-layers of bricks [lo, hi) whose samples rank `rank` of `ranks`
// reads for the range pass: consecutive shares as equal as whole layers
// allow. With more ranks than layers some ranks have none.
struct LayerShare {
  int lo = 0;
  int hi = 0;
};
LayerShare brick_layer_share(const BrickGrid& grid, int rank, int ranks);
// The share's samples: whole x-y slices of its layers.
VoxelRegion layer_share_region(const BrickGrid& grid, const LayerShare& share);
// The pieces (indices into `voxels`, each piece's sample count, in file
// order) rank `rank` of `ranks` reads for the range pass: consecutive runs
// as equal in samples as whole pieces allow.
std::vector<size_t> pvti_piece_share(const std::vector<int64_t>& voxels, int rank, int ranks);
// The samples a rank owning `box` samples: its bricks' voxels and `ghost`
// more on every side, clamped to the volume (empty for an empty box).
VoxelRegion owned_region(const BrickGrid& grid, const BrickBox& box, int ghost);

// The samples of `region` as a volume of their own: the type, rescale and
// axes of `volume`, its box where they sit in it. Reads only their bytes.
Volume copy_region(const Volume& volume, const VoxelRegion& region);

}  // namespace lamina
